#version 460
#extension GL_GOOGLE_include_directive : require
// environment_probe (tests only): per path slot, one direction drawn by
// environment_sample (into origin) with the density it reports (radiance.x)
// and environment_pdf of that direction (radiance.y); for the slot's own
// direction, environment_pdf (radiance.z) and environment_radiance (throughput).
#include "lib/environment.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.path_count) return;
  PathState p = paths[i];
  Rng rng = rng_make(i, 0u, frame.seed, 0u);
  float pdf;
  uvec2 bits = rng_next_bits(rng);
  vec3 w = environment_sample(bits, vec2(rng_next(rng), rng_next(rng)), pdf);
  p.origin = w;
  p.radiance = vec3(pdf, environment_pdf(w), environment_pdf(p.direction));
  p.throughput = environment_radiance(p.direction);
  paths[i] = p;
}
