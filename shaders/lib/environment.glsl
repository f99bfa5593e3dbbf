// The environment light: radiance seen in a direction, its sampling density
// over solid angle, and importance sampling of it (a constant radiance is
// sampled uniformly; a lat-long map by texel weight times solid angle from an
// alias table, with the density it realises stored per texel).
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
  return environment_texels[t.y * frame.environment.size.x + t.x].pdf;
}

// A world direction drawn from the environment's distribution from two uniform
// words (the texel) and u (the direction in it, or on the sphere); pdf is its
// density over solid angle (equal to environment_pdf of the direction).
vec3 environment_sample(uvec2 bits, vec2 u, out float pdf) {
  if (!environment_is_map()) {
    float z = 1.0 - 2.0 * u.x;
    float phi = 2.0 * EMBER_PI * u.y;
    float s = sqrt(max(0.0, 1.0 - z * z));
    pdf = 1.0 / (4.0 * EMBER_PI);
    return vec3(s * cos(phi), s * sin(phi), z);
  }
  AliasSlot s = environment_alias[alias_slot(frame.environment.alias_count, bits.x)];
  uint texel = alias_choose(s.own, s.alias, s.threshold, bits.y);
  uint row = texel / frame.environment.size.x, column = texel - row * frame.environment.size.x;
  vec3 w = latlong_direction_in_texel(uvec2(column, row), frame.environment.size, u.x, u.y);
  pdf = environment_texels[texel].pdf;
  // env_from_world is a rotation: its transpose maps back to the world.
  return normalize((transpose(frame.environment.env_from_world) * vec4(w, 0.0)).xyz);
}

#endif
