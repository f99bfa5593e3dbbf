// Body of the integrate_next_events pass for one path (shared with the megakernel).
#ifndef EMBER_STAGE_INTEGRATE_NEXT_EVENTS_GLSL
#define EMBER_STAGE_INTEGRATE_NEXT_EVENTS_GLSL
#include "lib/emission.glsl"
#include "lib/next_event.glsl"
#include "lib/environment.glsl"
#include "lib/path_draws.glsl"

void integrate_next_events_path(inout PathState p) {
  if (p.alive == 0u) return;
  GridFrame gf = grid_frame(p.time);  // the volume where it is at the path's time (lib/motion.glsl)
  velocity_begin_path(p.time);        // and its field then (lib/velocity.glsl)
  Rng rng = rng_make(p.pixel, p.sample_index, frame.seed, p.rng_dimension);
  vec3 beta = p.throughput * frame.albedo;
  uint steps = 0u;
  if (has_environment()) {
    // The environment as one more solid-angle technique: a direction from its
    // distribution, shadow transmittance to the bounds, MIS with phase.
    float p_env;
    // The texel words only for a map (a constant environment draws its direction alone).
    uvec2 texel_bits = environment_is_map() ? path_draw_bits(p, p.depth, EMBER_SLOT_ENVIRONMENT_TEXEL) : uvec2(0u);
    vec3 w = environment_sample(texel_bits,
                                path_draw_2d(p, p.depth, EMBER_SLOT_ENVIRONMENT_DIRECTION), p_env);
    if (p_env > 0.0) {
      float rho = hg_eval(dot(p.direction, w), frame.phase_g);
      vec3 o = (gf.index_from_world * vec4(p.origin, 1.0)).xyz;
      vec3 d = (gf.index_from_world * vec4(w, 0.0)).xyz;
      float T = shadow_transmittance(o, d, EMBER_FAR, path_draw_2d(p, p.depth, EMBER_SLOT_ENVIRONMENT_FLIGHT), rng, steps);
      // rho T L / p_env times the MIS weight p_env / (p_env + rho)
      if (T > 0.0) p.radiance += beta * (rho * T / (p_env + rho)) * environment_radiance(w);
    }
  }
  if (!has_emission()) {
    p.steps += steps;
    p.rng_dimension = rng.key.w;
    return;
  }
  uint brick;
  vec3 y_local = emission_sample_point(path_draw_bits(p, p.depth, EMBER_SLOT_EMISSION_BRICK),
                                       vec3(path_draw_2d(p, p.depth, EMBER_SLOT_EMISSION_POINT),
                                            path_draw_2d(p, p.depth, EMBER_SLOT_EMISSION_POINT_Z).x),
                                       brick);
  vec3 y = (gf.world_from_index * vec4(y_local, 1.0)).xyz;
  vec3 to_y = y - p.origin;
  float r = length(to_y);
  if (SPEC_TECHNIQUE == EMBER_TECHNIQUE_FNEE) {
    // Forward NEE: only the direction of y is kept; F(w) is estimated by the
    // segment estimator on a delta-tracked segment along w (it stops at the
    // first real collision instead of marching to y).
    if (r > 0.0) {
      vec3 w = to_y / r;
      float rho = hg_eval(dot(p.direction, w), frame.phase_g);
      vec3 o = (gf.index_from_world * vec4(p.origin, 1.0)).xyz;
      vec3 d = (gf.index_from_world * vec4(w, 0.0)).xyz;
      float p_e = emission_pdf_solid_angle(o, d);
      vec2 span = grid_clip(o, d);
      if (p_e > 0.0 && span.x < span.y) {
        vec3 entry = o + span.x * d;
        float d_exit = span.y - span.x;
        bool collided;
        vec3 collision_origin;
        float t = track_delta(entry, d, d_exit, path_draw_2d(p, p.depth, EMBER_SLOT_EMISSION_FLIGHT), rng, steps, collided,
                              collision_origin);
        vec3 E = segment_emission(entry, d, t, collided, collision_origin, d_exit,
                                  frame.residual_points != EMBER_RESIDUAL_POINTS_NEVER, rng, steps);
        p.radiance += beta * (rho / (p_e + rho)) * E;  // rho E / p_e times the MIS weight p_e / (p_e + rho)
      }
    }
  } else if (r > 0.0) {
    vec4 value = blurred_all(y_local);  // k_e(y) at the path's time: only nee needs it (fnee keeps just the direction)
    if (max_component(value.yzw) > 0.0) {
      vec3 w = to_y / r;
      float rho = hg_eval(dot(p.direction, w), frame.phase_g);
      vec3 o = (gf.index_from_world * vec4(p.origin, 1.0)).xyz;
      vec3 d = (gf.index_from_world * vec4(w, 0.0)).xyz;
      float T = shadow_transmittance(o, d, r, path_draw_2d(p, p.depth, EMBER_SLOT_EMISSION_FLIGHT), rng, steps);
      if (T > 0.0) {
        float p_v = emission_pdf_at(emission_brick_coord(brick));
        float p_e = emission_pdf_solid_angle(o, d);
        float mis = p_e / (p_e + rho);
        p.radiance += beta * (rho * T * mis / (p_v * r * r)) * value.yzw;
      }
    }
  }
  p.steps += steps;
  p.rng_dimension = rng.key.w;
}

#endif
