// The lat-long (equirectangular) mapping of environment maps, shared by the
// shaders and the host (which builds the texel alias table and checks it in tests).
//
// Map frame: +y is up; the map's horizontal centre looks along -z and u grows
// toward +x (to the right of a camera looking along -z with +y up). Row 0 is
// the top (theta = 0, straight up); theta = acos(y), phi = atan(x, -z).
// Inside a texel, directions are uniform in phi and in cos(theta), so the
// density over solid angle is constant per texel.
#ifndef EMBER_ENVIRONMENT_MAPPING_H
#define EMBER_ENVIRONMENT_MAPPING_H
#include "shared/language.h"
#include "shared/sampling.h"

EMBER_BEGIN_NAMESPACE

// Texel (column, row) seen in direction w (map frame, unit).
EMBER_INLINE uvec2 latlong_texel(vec3 w, uvec2 size) {
  float theta = acos(clamp(w.y, -1.0f, 1.0f));
  float phi = atan(w.x, -w.z);  // (-pi, pi], 0 at the centre column
  float u = 0.5f + phi / (2.0f * EMBER_PI);
  uint column = min(uint(max(u, 0.0f) * float(size.x)), size.x - 1u);
  uint row = min(uint(theta / EMBER_PI * float(size.y)), size.y - 1u);
  return uvec2(column, row);
}

// cos(theta) at the top edge of row `row` (row == height: the bottom pole).
EMBER_INLINE float latlong_row_edge_cos(uint row, uint height) {
  return cos(EMBER_PI * float(row) / float(height));
}

// Solid angle of one texel of row `row`.
EMBER_INLINE float latlong_texel_solid_angle(uint row, uvec2 size) {
  return 2.0f * EMBER_PI / float(size.x) * (latlong_row_edge_cos(row, size.y) - latlong_row_edge_cos(row + 1u, size.y));
}

// A direction inside texel (column, row) from (u1, u2) in [0,1)^2: uniform in
// phi and in cos(theta) over the texel.
EMBER_INLINE vec3 latlong_direction_in_texel(uvec2 texel, uvec2 size, float u1, float u2) {
  float phi = 2.0f * EMBER_PI * ((float(texel.x) + u1) / float(size.x) - 0.5f);
  float c0 = latlong_row_edge_cos(texel.y, size.y), c1 = latlong_row_edge_cos(texel.y + 1u, size.y);
  float cos_theta = clamp(c0 + (c1 - c0) * u2, -1.0f, 1.0f);
  float sin_theta = sqrt(max(0.0f, 1.0f - cos_theta * cos_theta));
  return vec3(sin_theta * sin(phi), cos_theta, -sin_theta * cos(phi));
}

// Sampling weight of a texel (before the solid angle): the mean of its channels,
// zero only where the texel is black in every channel.
EMBER_INLINE float environment_texel_weight(vec3 radiance) {
  return (radiance.x + radiance.y + radiance.z) * (1.0f / 3.0f);
}

EMBER_END_NAMESPACE
#endif
