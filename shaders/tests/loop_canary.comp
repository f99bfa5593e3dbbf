#version 460
#extension GL_GOOGLE_include_directive : require
// loop_canary: counts pc.sample_index loop iterations into counters[1 + invocation].
// Mesa 22.3's lavapipe silently stops loops after ~65535 iterations; the
// canary test checks an exact 200000.
#include "lib/resources.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.path_count) return;
  uint n = 0u;
  for (uint k = 0u; k < pc.sample_index; ++k) n += 1u + (k & 0u) * counters[0];
  counters[1u + i] = n;
}
