#version 460
#extension GL_GOOGLE_include_directive : require
// accumulate_film: adds the wave's samples of each pixel to its running sums
// (double), in sample order, so the sums do not depend on how many samples a
// wave holds. Reads: paths. Writes: film, counters (non-finite samples,
// skipped; the largest |sample|). One invocation per pixel, so no atomics on film.
#include "lib/stage_accumulate_film.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint pixel = gl_GlobalInvocationID.x, pixels = film_pixel_count();
  if (pixel >= pixels) return;
  FilmPixel f = film[pixel];
  float largest = 0.0;
  for (uint slot = pixel; slot < pc.path_count; slot += pixels) accumulate_film_path(f, largest, paths[slot]);
  film[pixel] = f;
  atomicMax(counters[EMBER_COUNTER_MAX_SAMPLE], floatBitsToUint(largest));  // bits of a float >= 0 order as it does
}
