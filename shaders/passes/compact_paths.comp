#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_ballot : require
// compact_paths: lists the indices of the paths still alive in path_list (the
// count was zeroed before), so that the following per-path passes run only
// over live paths, in fully occupied SIMD groups. One atomic per subgroup;
// within a subgroup the order of paths is kept. Reads: paths. Writes: path list.
#include "lib/resources.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  bool alive = i < pc.path_count && paths[i].alive != 0u;
  uvec4 ballot = subgroupBallot(alive);
  uint n = subgroupBallotBitCount(ballot);
  uint base = 0u;
  if (subgroupElect() && n > 0u) base = atomicAdd(path_list_header.count, n);
  base = subgroupBroadcastFirst(base);
  if (alive) path_list[base + subgroupBallotExclusiveBitCount(ballot)] = i;
}
