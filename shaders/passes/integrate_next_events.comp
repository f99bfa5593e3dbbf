#version 460
#extension GL_GOOGLE_include_directive : require
// integrate_next_events: at each scattering vertex (an alive path after
// track_segments), samples a point y ~ p_V of the emission distribution and adds
//   beta rho(w_in, w) T(x, y) k_e(y) / (p_V(y) r^2) * p_e(w) / (p_e(w) + rho)
// with beta = throughput * albedo (estimators.md, nee and nee-rr), or for fnee
//   beta rho(w_in, w) E(w) / (p_e(w) + rho)
// with E the segment estimate of F(w) on a delta-tracked segment along w. The
// MIS weight is on the direction alone; its complement goes to the
// phase-sampled segment (see scatter). Reads: paths, brick grid, emission alias table.
// Writes: paths (radiance, rng dimension, steps). One invocation per path.
// Runs only for nee / nee-rr / fnee. Invariant: p_V > 0 wherever k_e can be > 0.
#include "lib/stage_integrate_next_events.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i;
  if (!path_slot(i)) return;
  PathState p = paths[i];
  if (p.alive == 0u) return;
  integrate_next_events_path(p);
  paths[i] = p;
}
