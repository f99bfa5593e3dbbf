#version 460
#extension GL_GOOGLE_include_directive : require
// generate_camera_rays: one primary ray per pixel for the wave's sample index.
// Reads: frame.camera. Writes: paths[pixel] (origin, direction, rng dimension,
// radiance 0, throughput 1, depth 0, alive). One invocation per pixel. Dimensions 0 and 1 of the
// sample's random sequence are the pixel jitter (box filter).
#include "lib/stage_generate_camera_rays.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint pixel = gl_GlobalInvocationID.x;
  if (pixel >= pc.pixel_count) return;
  paths[pixel] = generate_camera_ray(pixel, pc.sample_index);
}
