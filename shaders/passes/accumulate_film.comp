#version 460
#extension GL_GOOGLE_include_directive : require
// accumulate_film: adds each path's radiance to its pixel's running sums (double).
// Reads: paths. Writes: film, counters[0] (non-finite samples, skipped).
// One invocation per pixel; one path per pixel per wave, so no atomics on film.
#include "lib/stage_accumulate_film.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.pixel_count) return;
  accumulate_film_path(paths[i]);
}
