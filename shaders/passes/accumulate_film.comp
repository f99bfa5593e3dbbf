#version 460
#extension GL_GOOGLE_include_directive : require
// accumulate_film: adds each path's radiance to its pixel's running sums (double).
// Reads: paths. Writes: film, counters[0] (non-finite samples, skipped).
// One invocation per pixel; one path per pixel per wave, so no atomics on film.
#include "lib/resources.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.pixel_count) return;
  PathState p = paths[i];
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
