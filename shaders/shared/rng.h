// Counter-based random numbers keyed by (seed, pixel, sample index, dimension):
// every draw is a pure hash of its key, so an image does not depend on how its
// samples are split into passes. Hash: pcg4d (Jarzynski & Olano, JCGT 2020).
#ifndef EMBER_RNG_H
#define EMBER_RNG_H
#include "shared/language.h"

EMBER_BEGIN_NAMESPACE

struct Rng {
  uvec4 key;                // (pixel, sample index, seed, dimension)
};

EMBER_INLINE uvec4 rng_pcg4d(uvec4 v) {
  v = v * 1664525u + uvec4(1013904223u);
  v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
  v = v ^ (v >> uvec4(16u));
  v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
  return v;
}

EMBER_INLINE Rng rng_make(uint pixel, uint sample_index, uint seed, uint dimension) {
  Rng r;
  r.key = uvec4(pixel, sample_index, seed, dimension);
  return r;
}

// Uniform in [0, 1), 24 bits; consumes one dimension.
EMBER_INLINE float rng_next(EMBER_INOUT(Rng) r) {
  uvec4 h = rng_pcg4d(r.key);
  r.key.w += 1u;
  return float(h.x >> 8u) * (1.0f / 16777216.0f);
}

// Two independent uniform 32-bit words; consumes one dimension. For discrete
// sampling whose realised probabilities must be known exactly (alias tables).
EMBER_INLINE uvec2 rng_next_bits(EMBER_INOUT(Rng) r) {
  uvec4 h = rng_pcg4d(r.key);
  r.key.w += 1u;
  return uvec2(h.x, h.y);
}

EMBER_END_NAMESPACE
#endif
