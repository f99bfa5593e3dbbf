// Body of the accumulate_film pass for one path (shared with the megakernel).
#ifndef EMBER_STAGE_ACCUMULATE_FILM_GLSL
#define EMBER_STAGE_ACCUMULATE_FILM_GLSL
#include "lib/resources.glsl"

void accumulate_film_path(PathState p) {
  vec3 L = p.radiance;
  if (any(isnan(L)) || any(isinf(L))) {
    atomicAdd(counters[0], 1u);
    return;
  }
  FilmPixel f = film[p.pixel];
  for (int c = 0; c < 3; ++c) {
    double v = double(L[c]);
    f.sum[c] += v;
    f.sum_sq[c] += v * v;
  }
  f.steps += double(p.steps);
  f.samples += 1.0lf;
  film[p.pixel] = f;
}

#endif
