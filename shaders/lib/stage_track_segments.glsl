// Body of the track_segments pass for one path (shared with the megakernel).
#ifndef EMBER_STAGE_TRACK_SEGMENTS_GLSL
#define EMBER_STAGE_TRACK_SEGMENTS_GLSL
#include "lib/emission.glsl"
#include "lib/environment.glsl"
#include "lib/exact.glsl"
#include "lib/path_draws.glsl"

void track_segments_path(inout PathState p) {
  if (p.alive == 0u) return;
  GridFrame gf = grid_frame(p.time);  // the volume where it is at the path's time (lib/motion.glsl)
  velocity_begin_path(p.time);        // and its field then (lib/velocity.glsl)
  Rng rng = rng_make(p.pixel, p.sample_index, frame.seed, p.rng_dimension);
  vec3 o = (gf.index_from_world * vec4(p.origin, 1.0)).xyz;     // local index space
  vec3 d = (gf.index_from_world * vec4(p.direction, 0.0)).xyz;  // index units per world unit
  vec2 span = grid_clip(o, d);
  bool scatters = false;
  if (SPEC_ESTIMATOR == EMBER_ESTIMATOR_EXACT) {
    // Non-scattering volume: the whole ray integrated exactly (lib/exact.glsl).
    float T = 1.0;
    if (span.x < span.y) {
      uint steps = 0u;
      p.radiance += p.throughput * exact_radiance(o + span.x * d, d, span.y - span.x, steps, T);
      p.steps += steps;
    }
    if (has_environment()) p.radiance += (p.throughput * T) * environment_radiance(p.direction);
  } else if (span.x < span.y) {
    // Measure t from the grid entry so that far cameras keep float precision.
    o += span.x * d;
    float d_exit = span.y - span.x;
    bool collided;
    vec3 collision_origin;
    uint steps = 0u;
    float t = track_delta(o, d, d_exit, path_draw_2d(p, p.depth, EMBER_SLOT_FREE_FLIGHT), rng, steps, collided, collision_origin);
    if (has_emission())
      p.radiance += (p.throughput * p.emission_weight) *
                    segment_emission(o, d, t, collided, collision_origin, d_exit,
                                     residual_points_on_segment(p.depth), rng, steps);
    p.steps += steps;
    scatters = collided && has_scattering() && p.depth < frame.max_depth;
    if (scatters) p.origin += (span.x + t) * p.direction;  // world space: t and span are world distances
    if (!collided && has_environment())
      p.radiance += (p.throughput * p.environment_weight) * environment_radiance(p.direction);
  } else if (has_environment()) {
    p.radiance += (p.throughput * p.environment_weight) * environment_radiance(p.direction);  // misses the volume
  }
  p.alive = scatters ? 1u : 0u;
  p.rng_dimension = rng.key.w;
}

#endif
