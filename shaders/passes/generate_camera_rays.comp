#version 460
#extension GL_GOOGLE_include_directive : require
// generate_camera_rays: one primary ray per pixel for the wave's sample index.
// Reads: frame.camera. Writes: paths[pixel] (origin, direction, rng dimension,
// radiance 0, throughput 1, depth 0, alive). One invocation per pixel. Dimensions 0 and 1 of the
// sample's random sequence are the pixel jitter (box filter).
#include "lib/resources.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint pixel = gl_GlobalInvocationID.x;
  if (pixel >= pc.pixel_count) return;
  uvec2 size = frame.film_size;
  uint x = pixel % size.x, y = pixel / size.x;
  Rng rng = rng_make(pixel, pc.sample_index, frame.seed, 0u);
  float jx = rng_next(rng), jy = rng_next(rng);
  float sx = 2.0 * (float(x) + jx) / float(size.x) - 1.0;  // -1 left .. +1 right
  float sy = 1.0 - 2.0 * (float(y) + jy) / float(size.y);  // +1 top .. -1 bottom
  CameraParams cam = frame.camera;
  PathState p;
  if (cam.projection == EMBER_PROJECTION_ORTHOGRAPHIC) {
    p.origin = cam.position + cam.ortho_half_height * (sx * cam.aspect * cam.right + sy * cam.up);
    p.direction = cam.forward;
  } else {
    p.origin = cam.position;
    p.direction = normalize(cam.forward + cam.tan_half_fov * (sx * cam.aspect * cam.right + sy * cam.up));
  }
  p.pixel = pixel;
  p.sample_index = pc.sample_index;
  p.radiance = vec3(0.0);
  p.rng_dimension = rng.key.w;
  p.throughput = vec3(1.0);
  p.steps = 0u;
  p.depth = 0u;
  p.alive = 1u;
  p.emission_weight = 1.0;
  p.environment_weight = 1.0;
  paths[pixel] = p;
}
