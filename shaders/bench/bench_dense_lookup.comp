#version 460
#extension GL_GOOGLE_include_directive : require
// bench_dense_lookup: see lib/bench.glsl (BENCH_DENSE_LOOKUP).
#define BENCH_DENSE_LOOKUP
#include "lib/bench.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < pc.path_count) bench_main(i);
}
