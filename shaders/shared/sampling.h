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

const float EMBER_PI = 3.14159265358979323846f;

// Henyey-Greenstein phase function of the cosine between the direction of
// travel before and after scattering; normalised over the sphere (1/sr).
EMBER_INLINE float hg_eval(float cos_theta, float g) {
  float d = 1.0f + g * g - 2.0f * g * cos_theta;
  return (1.0f - g * g) / (4.0f * EMBER_PI * d * sqrt(d));
}

// Cosine sampled from hg_eval by inversion, u in [0,1), for every g, with no
// isotropic shortcut (sampling isotropically for small g while evaluating
// HG(g) biased the estimate by up to 3|g|). With s = 2u - 1 the usual form
// (1 + g^2 - ((1 - g^2) / (1 + g s))^2) / (2g) cancels catastrophically as
// g -> 0; multiplied out over (1 + g s)^2 it is
//   cos = (s + g (3 + s^2 - g^2 + 2 g s + g^2 s^2) / 2) / (1 + g s)^2,
// exactly s at g = 0, but that numerator cancels near s = -1/g for large |g|.
// Each form is used where it is accurate (float error measured below 5e-6 on
// both sides of |g| = 0.5; tests/unit/phase_test.cpp).
EMBER_INLINE float hg_sample_cos(float g, float u) {
  float s = 2.0f * u - 1.0f;
  float a = 1.0f + g * s;
  float c;
  if (abs(g) < 0.5f) {
    c = (s + 0.5f * g * (3.0f + s * s - g * g + 2.0f * g * s + g * g * s * s)) / (a * a);
  } else {
    float r = (1.0f - g * g) / a;
    c = (1.0f + g * g - r * r) / (2.0f * g);
  }
  return clamp(c, -1.0f, 1.0f);
}

// A unit direction at cosine `cos_theta` from unit `w` and azimuth 2 pi u
// (orthonormal basis of Duff et al. 2017).
EMBER_INLINE vec3 direction_around(vec3 w, float cos_theta, float u) {
  float sign = w.z >= 0.0f ? 1.0f : -1.0f;
  float a = -1.0f / (sign + w.z);
  float b = w.x * w.y * a;
  vec3 t = vec3(1.0f + sign * w.x * w.x * a, sign * b, -sign * w.x);
  vec3 bt = vec3(b, sign + w.y * w.y * a, -w.y);
  float sin_theta = sqrt(max(0.0f, 1.0f - cos_theta * cos_theta));
  float phi = 2.0f * EMBER_PI * u;
  return normalize(sin_theta * (cos(phi) * t + sin(phi) * bt) + cos_theta * w);
}

// Alias-table sampling from 32-bit uniforms: the slot is floor(a * count / 2^32)
// (exact, from the 64-bit product), and the slot keeps its own entry when
// b < threshold. Slot s is drawn by ceil((s+1) 2^32 / count) - ceil(s 2^32 / count)
// of the 2^32 values of a, so realised probabilities are exact ratios.
EMBER_INLINE uint alias_slot(uint count, uint a) {
  uint msb, lsb;
  umulExtended(a, count, msb, lsb);
  return msb;
}
EMBER_INLINE uint alias_choose(uint own, uint alias, uint threshold, uint b) { return b < threshold ? own : alias; }

// Per-channel maximum of an RGB value.
EMBER_INLINE float max_component(vec3 v) { return max(v.x, max(v.y, v.z)); }

EMBER_END_NAMESPACE
#endif
