#version 460
#extension GL_GOOGLE_include_directive : require
// bench_tracking: see lib/bench.glsl (BENCH_TRACKING).
#define BENCH_TRACKING
#include "lib/bench.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < pc.path_count) bench_main(i);
}
