// Pure sampling and quantisation math used by the shaders and by CPU unit tests.
#ifndef EMBER_SAMPLING_H
#define EMBER_SAMPLING_H
#include "shared/language.h"

EMBER_BEGIN_NAMESPACE

// Exponential with unit rate from u in [0,1): optical depth to the next tentative collision.
EMBER_INLINE float sample_exponential(float u) { return -log(1.0f - u); }

// Decoding of a quantised voxel value; the host builds majorants from the same
// function so the bound holds for exactly what the shader reads.
EMBER_INLINE float quant_decode(float value_min, float value_step, uint q) {
  return value_min + float(q) * value_step;
}

// Trilinear interpolation weights at fraction f in a lattice cell, corner c in [0,8): bit 0 = x.
EMBER_INLINE float trilinear_weight(vec3 f, uint c) {
  float wx = (c & 1u) != 0u ? f.x : 1.0f - f.x;
  float wy = (c & 2u) != 0u ? f.y : 1.0f - f.y;
  float wz = (c & 4u) != 0u ? f.z : 1.0f - f.z;
  return wx * wy * wz;
}

// Per-channel maximum of an RGB value.
EMBER_INLINE float max_component(vec3 v) { return max(v.x, max(v.y, v.z)); }

EMBER_END_NAMESPACE
#endif
