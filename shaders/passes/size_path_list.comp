#version 460
#extension GL_GOOGLE_include_directive : require
// size_path_list: one invocation turns the live-path count into the indirect
// dispatch of the per-path passes that read the list.
#include "lib/resources.glsl"

layout(local_size_x = 1) in;

void main() {
  uint n = path_list_header.count;
  path_list_header.groups = uvec3((n + EMBER_WORKGROUP_SIZE - 1u) / EMBER_WORKGROUP_SIZE, 1u, 1u);
}
