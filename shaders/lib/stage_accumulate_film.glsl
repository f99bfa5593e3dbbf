// Body of the accumulate_film pass for one path (shared with the megakernel).
#ifndef EMBER_STAGE_ACCUMULATE_FILM_GLSL
#define EMBER_STAGE_ACCUMULATE_FILM_GLSL
#include "lib/resources.glsl"

// Adds one finished path to its pixel's sums `f` (a non-finite one is counted
// instead); `largest` keeps the largest |sample| seen (a heavy tail shows there
// long before it shows in a standard error).
void accumulate_film_path(inout FilmPixel f, inout float largest, PathState p) {
  vec3 L = p.radiance;
  if (any(isnan(L)) || any(isinf(L))) {
    atomicAdd(counters[EMBER_COUNTER_NON_FINITE], 1u);
    return;
  }
  largest = max(largest, max_component(abs(L)));
  for (int c = 0; c < 3; ++c) {
    double v = double(L[c]);
    f.sum[c] += v;
    f.sum_sq[c] += v * v;
  }
  f.steps += double(p.steps);
  f.samples += 1.0lf;
}

#endif
