#version 460
#extension GL_GOOGLE_include_directive : require
// scatter: at each active path's collision, weights the throughput by the
// albedo, applies Russian roulette from depth rr_depth on (unbiased: survivors
// are divided by their survival probability), and samples the next direction
// from the Henyey-Greenstein phase function. With nee / nee-rr, the next
// segment's emission gets the MIS weight rho / (rho + p_e(w)) of the sampled
// direction. Reads and writes: paths. One invocation per path. Runs only when
// the scene scatters (albedo > 0).
#include "lib/stage_scatter.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i;
  if (!path_slot(i)) return;
  PathState p = paths[i];
  if (p.alive == 0u) return;
  scatter_path(p);
  paths[i] = p;
}
