#version 460
#extension GL_GOOGLE_include_directive : require
// accumulate_film: adds the wave's samples of each pixel to its running sums
// (double), in sample order, so the sums do not depend on how many samples a
// wave holds. Reads: paths. Writes: film, counters (non-finite samples,
// skipped; the largest |sample|). One invocation per film pixel of the wave,
// so no atomics on film; the bound film chunk starts at film pixel film_base.
#include "lib/stage_accumulate_film.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint j = gl_GlobalInvocationID.x, n = pc.range_pixels;
  if (j >= n) return;
  uint index = wave_film_pixel(j) - pc.film_base;
  FilmPixel f = film[index];
  float largest = 0.0;
  for (uint slot = j; slot < pc.path_count; slot += n) accumulate_film_path(f, largest, paths[slot]);
  film[index] = f;
  atomicMax(counters[EMBER_COUNTER_MAX_SAMPLE], floatBitsToUint(largest));  // bits of a float >= 0 order as it does
}
