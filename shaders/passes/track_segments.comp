#version 460
#extension GL_GOOGLE_include_directive : require
// track_segments: delta tracking from each path's origin to its first real
// collision, collecting the segment's emission with the point, line or combined
// estimator (estimators.md). Reads: paths, brick grid. Writes: paths (radiance,
// rng dimension, steps). One invocation per path. The path ends at its first
// real collision (emission-absorption; scattering comes with the next-event
// passes), so throughput is kept for the bounces to come.
#include "lib/emission.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.pixel_count) return;
  PathState p = paths[i];
  Rng rng = rng_make(p.pixel, p.sample_index, frame.seed, p.rng_dimension);
  vec3 o = (frame.grid.index_from_world * vec4(p.origin, 1.0)).xyz;     // local index space
  vec3 d = (frame.grid.index_from_world * vec4(p.direction, 0.0)).xyz;  // index units per world unit
  vec2 span = grid_clip(o, d);
  if (span.x < span.y) {
    // Measure t from the grid entry so that far cameras keep float precision.
    o += span.x * d;
    float d_exit = span.y - span.x;
    bool collided;
    uint steps = 0u;
    float t = track_delta(o, d, d_exit, rng, steps, collided);
    p.radiance += p.throughput * segment_emission(o, d, t, collided, d_exit, steps);
    p.steps += steps;
  }
  p.rng_dimension = rng.key.w;
  paths[i] = p;
}
