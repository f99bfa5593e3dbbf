#version 460
#extension GL_GOOGLE_include_directive : require
// transmittance_probe (tests only): for each path slot, one ratio-tracked
// shadow transmittance estimate from its origin along its direction to the
// grid's exit (shadow_transmittance, roulette included) into radiance.x and
// its steps into steps; random numbers from (pixel, sample_index, frame.seed).
#include "lib/next_event.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.path_count) return;
  PathState p = paths[i];
  Rng rng = rng_make(p.pixel, p.sample_index, frame.seed, 0u);
  vec3 o = (frame.grid.index_from_world * vec4(p.origin, 1.0)).xyz;
  vec3 d = (frame.grid.index_from_world * vec4(p.direction, 0.0)).xyz;
  uint steps = 0u;
  p.radiance.x = shadow_transmittance(o, d, EMBER_FAR, vec2(rng_next(rng), rng_next(rng)), rng, steps);
  p.steps = steps;
  paths[i] = p;
}
