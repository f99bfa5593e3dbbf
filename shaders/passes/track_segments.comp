#version 460
#extension GL_GOOGLE_include_directive : require
// track_segments: delta tracking from each active path's origin to its next
// real collision, collecting the segment's emission with the point, line or
// combined estimator (estimators.md). Reads: paths, brick grid. Writes: paths
// (radiance, rng dimension, steps; at a collision that will scatter, origin =
// the collision point; otherwise alive = 0). One invocation per path.
// The emission term never ends a path: it goes on if the scene scatters
// (albedo > 0) and its depth is below max_depth. A segment that leaves the
// volume without a real collision sees the environment (transmittance 1 then:
// delta tracking already decided that it escaped).
#include "lib/stage_track_segments.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i;
  if (!path_slot(i)) return;
  PathState p = paths[i];
  if (p.alive == 0u) return;
  track_segments_path(p);
  paths[i] = p;
}
