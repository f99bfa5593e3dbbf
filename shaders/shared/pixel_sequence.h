// Where in its pixel a camera sample lands: point `sample_index` of a 2D Sobol
// (0,2)-sequence, Owen-scrambled per pixel and seed. Every prefix of 2^m points
// puts one point in each elementary interval of area 2^-m (1 x 2^-m, 2^-1 x
// 2^-(m-1), ..., 2^-m x 1), so a pixel's footprint is integrated like a
// stratified grid at every power of two while staying progressive (no total
// sample count needed) and keyed by the global sample index only (shards of a
// render draw the same points). Owen's nested scrambling keeps each point
// uniform on the pixel (the estimate stays unbiased) and makes pixels
// independent. Scrambling follows the definition: bit k of a coordinate is
// flipped by a hash of (pixel, seed, dimension, the k bits above it).
#ifndef EMBER_PIXEL_SEQUENCE_H
#define EMBER_PIXEL_SEQUENCE_H
#include "shared/language.h"
#include "shared/rng.h"

EMBER_BEGIN_NAMESPACE

// The first two Sobol generator matrices applied to index i (32-bit fixed point):
// dimension 0 is the van der Corput radical inverse (bit reversal), dimension 1
// uses direction numbers v_0 = 2^31, v_j = v_{j-1} ^ (v_{j-1} >> 1).
EMBER_INLINE uvec2 sobol_2d(uint i) {
  uint x = 0u, y = 0u, v = 0x80000000u;
  for (uint j = 0u; j < 32u && (i >> j) != 0u; ++j) {
    if (((i >> j) & 1u) != 0u) {
      x ^= 0x80000000u >> j;
      y ^= v;
    }
    v ^= v >> 1u;
  }
  return uvec2(x, y);
}

// Owen (nested uniform) scrambling of the top 24 bits of x, the bits a float
// in [0, 1) keeps; one tree of random flips per `key`.
EMBER_INLINE uint owen_scramble_24(uint x, uvec3 key) {
  uint scrambled = x;
  for (uint k = 0u; k < 24u; ++k) {
    // Node of the binary tree at depth k: the k leading bits of x, marked by a leading 1.
    uint node = (k == 0u ? 0u : (x >> (32u - k))) | (1u << k);
    // The top bit: pcg4d's low bits are products' low bits, poorly mixed across keys.
    if ((rng_pcg4d(uvec4(key, node)).x >> 31u) != 0u) scrambled ^= 0x80000000u >> k;
  }
  return scrambled;
}

// Sub-pixel position in [0, 1)^2 of sample `sample_index` of `pixel` (24-bit values).
EMBER_INLINE vec2 pixel_sample_position(uint pixel, uint sample_index, uint seed) {
  uvec2 s = sobol_2d(sample_index);
  // Keys distinct from every rng_make key's layout (dimension slot 0xFFFFFFF0 + axis).
  uint x = owen_scramble_24(s.x, uvec3(pixel, seed, 0xFFFFFFF0u));
  uint y = owen_scramble_24(s.y, uvec3(pixel, seed, 0xFFFFFFF1u));
  return vec2(float(x >> 8u), float(y >> 8u)) * (1.0f / 16777216.0f);
}

EMBER_END_NAMESPACE
#endif
