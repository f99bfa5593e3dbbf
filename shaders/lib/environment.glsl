// The environment light: radiance seen in a direction, its sampling density
// over solid angle, and importance sampling of it (a constant radiance is
// sampled uniformly; a lat-long map by texel weight times solid angle, rows by
// the marginal CDF, then texels by each row's conditional CDF).
#ifndef EMBER_ENVIRONMENT_GLSL
#define EMBER_ENVIRONMENT_GLSL
#include "lib/resources.glsl"

bool environment_is_map() { return has_environment_map(); }

uvec2 environment_texel_of(vec3 w_world) {
  vec3 w = (frame.environment.env_from_world * vec4(w_world, 0.0)).xyz;
  return latlong_texel(w, frame.environment.size);
}

// Radiance arriving from direction w_world (unit) at a point that sees the environment.
vec3 environment_radiance(vec3 w_world) {
  if (!environment_is_map()) return frame.environment.scale;
  uvec2 t = environment_texel_of(w_world);
  return frame.environment.scale * environment_texels[t.y * frame.environment.size.x + t.x].radiance;
}

// Density over solid angle of environment_sample choosing w_world.
float environment_pdf(vec3 w_world) {
  if (!environment_is_map()) return 1.0 / (4.0 * EMBER_PI);
  uvec2 t = environment_texel_of(w_world);
  vec3 radiance = environment_texels[t.y * frame.environment.size.x + t.x].radiance;
  return environment_texel_weight(radiance) * frame.environment.inv_total_weight;
}

// Binary searches for the first entry whose inclusive CDF value exceeds u (a
// zero-probability entry repeats the previous value and is never chosen).
uint environment_search_rows(float u) {
  uint lo = 0u, hi = frame.environment.size.y - 1u;
  while (lo < hi) {
    uint mid = (lo + hi) / 2u;
    if (environment_row_cdf[mid] > u) hi = mid; else lo = mid + 1u;
  }
  return lo;
}

uint environment_search_row(uint row, float u) {
  uint base = row * frame.environment.size.x;
  uint lo = 0u, hi = frame.environment.size.x - 1u;
  while (lo < hi) {
    uint mid = (lo + hi) / 2u;
    if (environment_texels[base + mid].row_cdf > u) hi = mid; else lo = mid + 1u;
  }
  return lo;
}

// A world direction drawn from the environment's distribution; pdf is its
// density over solid angle (equal to environment_pdf of the direction).
vec3 environment_sample(inout Rng rng, out float pdf) {
  if (!environment_is_map()) {
    float z = 1.0 - 2.0 * rng_next(rng);
    float phi = 2.0 * EMBER_PI * rng_next(rng);
    float s = sqrt(max(0.0, 1.0 - z * z));
    pdf = 1.0 / (4.0 * EMBER_PI);
    return vec3(s * cos(phi), s * sin(phi), z);
  }
  uint row = environment_search_rows(rng_next(rng));
  uint column = environment_search_row(row, rng_next(rng));
  float u1 = rng_next(rng), u2 = rng_next(rng);
  vec3 w = latlong_direction_in_texel(uvec2(column, row), frame.environment.size, u1, u2);
  vec3 radiance = environment_texels[row * frame.environment.size.x + column].radiance;
  pdf = environment_texel_weight(radiance) * frame.environment.inv_total_weight;
  // env_from_world is a rotation: its transpose maps back to the world.
  return normalize((transpose(frame.environment.env_from_world) * vec4(w, 0.0)).xyz);
}

#endif
