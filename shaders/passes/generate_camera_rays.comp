#version 460
#extension GL_GOOGLE_include_directive : require
// generate_camera_rays: the primary rays of one wave. A wave holds `k` samples
// of each of its range_pixels film pixels (k = path_count / range_pixels, more
// than 1 on small films so the device stays busy): slot j + i * range_pixels
// is film pixel first_pixel + j, sample sample_index + i.
// Reads: frame.camera. Writes: paths[slot] (origin, direction, rng dimension,
// radiance 0, throughput 1, depth 0, alive). One invocation per slot.
// Dimensions 0 and 1 of the sample's random sequence are the pixel jitter (box
// filter), drawn even without jitter so the later dimensions stay the same.
#include "lib/stage_generate_camera_rays.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint slot = gl_GlobalInvocationID.x;
  if (slot >= pc.path_count) return;
  uint q = wave_film_pixel(slot % pc.range_pixels);
  paths[slot] = generate_camera_ray(image_pixel(q), pc.sample_index + slot / pc.range_pixels);
}
