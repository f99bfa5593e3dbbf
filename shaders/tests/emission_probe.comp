#version 460
#extension GL_GOOGLE_include_directive : require
// emission_probe (tests only): for each path slot, p_e of its direction from
// its origin into radiance.x, and one brick drawn from the emission alias table
// (with the uniform bits (pixel, sample_index)) into steps.
#include "lib/next_event.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.path_count) return;
  PathState p = paths[i];
  vec3 o = (frame.grid.index_from_world * vec4(p.origin, 1.0)).xyz;
  vec3 d = (frame.grid.index_from_world * vec4(p.direction, 0.0)).xyz;
  p.radiance.x = emission_pdf_solid_angle(o, d);
  p.steps = emission_sample_brick(uvec2(p.pixel, p.sample_index));
  paths[i] = p;
}
