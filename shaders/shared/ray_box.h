// Ray against an axis-aligned box (slab test), shared so CPU unit tests check
// the same code the shaders run.
#ifndef EMBER_RAY_BOX_H
#define EMBER_RAY_BOX_H
#include "shared/language.h"

EMBER_BEGIN_NAMESPACE

// The part of [t0, t1] of the ray o + t*d inside the box [lo, hi]; empty if
// x >= y. A ray parallel to a slab is inside it when o lies within it. A box
// with lo > hi on any axis is empty: the slab test alone would swap its bounds
// and return the box [hi, lo] (an empty active box then cost a whole brick).
EMBER_INLINE vec2 clip_to_box(vec3 o, vec3 d, vec3 lo, vec3 hi, float t0, float t1) {
  for (int a = 0; a < 3; ++a) {
    if (lo[a] > hi[a]) return vec2(1.0f, 0.0f);
    if (d[a] == 0.0f) {
      if (o[a] < lo[a] || o[a] > hi[a]) return vec2(1.0f, 0.0f);
    } else {
      float ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
      t0 = max(t0, min(ta, tb));
      t1 = min(t1, max(ta, tb));
    }
  }
  return vec2(t0, t1);
}

EMBER_END_NAMESPACE
#endif
