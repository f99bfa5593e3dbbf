// Body of the scatter pass for one path (shared with the megakernel).
#ifndef EMBER_STAGE_SCATTER_GLSL
#define EMBER_STAGE_SCATTER_GLSL
#include "lib/next_event.glsl"
#include "lib/environment.glsl"
#include "lib/path_draws.glsl"

void scatter_path(inout PathState p) {
  if (p.alive == 0u) return;
  GridFrame gf = grid_frame(p.time);  // the volume where it is at the path's time (lib/motion.glsl)
  velocity_begin_path(p.time);        // and its field then (lib/velocity.glsl)
  const uint bounce = p.depth;  // this vertex's pairs: the depth before its scattering event counts
  vec2 u_decide = path_draw_2d(p, bounce, EMBER_SLOT_DECISIONS);
  p.throughput *= frame.albedo;  // collision estimator of in-scattering: sigma_s / sigma_t
  p.depth += 1u;
  if (p.depth >= frame.rr_depth) {
    // Survival in proportion to the throughput, so a survivor's weight never
    // exceeds 1. A cap below 1 (0.95 before) made weights grow as 0.95^-k with
    // albedo 1: an infinite-variance estimate in dense media. Albedo 1 is then
    // never cut by roulette; max_depth bounds such paths.
    float survive = min(max_component(p.throughput), 1.0);
    if (u_decide.x >= survive) {
      p.alive = 0u;
    } else {
      p.throughput /= survive;
    }
  }
  if (p.alive != 0u && SPEC_TECHNIQUE == EMBER_TECHNIQUE_FNEE_CONNECTED) {
    // One ray per vertex: w from q = c p_ph + (1 - c) p_e; the segment along w
    // collects emission and continues the path, both with weight rho / q <= 1 / c.
    const float c = EMBER_FNEE_CONNECTED_PHASE_FRACTION;
    vec3 w_in = p.direction;
    vec3 w;
    if (!has_emission() || u_decide.y < c) {
      vec2 u_direction = path_draw_2d(p, bounce, EMBER_SLOT_DIRECTION);
      w = direction_around(w_in, hg_sample_cos(frame.phase_g, u_direction.x), u_direction.y);
    } else {
      uint brick;
      vec3 y_local = emission_sample_point(path_draw_bits(p, bounce, EMBER_SLOT_EMISSION_BRICK),
                                           vec3(path_draw_2d(p, bounce, EMBER_SLOT_EMISSION_POINT),
                                                path_draw_2d(p, bounce, EMBER_SLOT_EMISSION_POINT_Z).x),
                                           brick);
      vec3 to_y = (gf.world_from_index * vec4(y_local, 1.0)).xyz - p.origin;
      w = length(to_y) > 0.0 ? normalize(to_y) : w_in;
    }
    float rho = hg_eval(dot(w_in, w), frame.phase_g);
    float p_e = 0.0;
    if (has_emission()) {
      vec3 o = (gf.index_from_world * vec4(p.origin, 1.0)).xyz;
      vec3 d = (gf.index_from_world * vec4(w, 0.0)).xyz;
      p_e = emission_pdf_solid_angle(o, d);
    }
    float q = !has_emission() ? rho : c * rho + (1.0 - c) * p_e;
    p.throughput *= rho / q;
    p.direction = w;
    p.emission_weight = 1.0;
    p.environment_weight = 1.0;
  } else if (p.alive != 0u) {
    vec2 u_direction = path_draw_2d(p, bounce, EMBER_SLOT_DIRECTION);
    float cos_theta = hg_sample_cos(frame.phase_g, u_direction.x);
    p.direction = direction_around(p.direction, cos_theta, u_direction.y);
    p.emission_weight = 1.0;
    p.environment_weight = 1.0;
    float rho = hg_eval(cos_theta, frame.phase_g);
    if (SPEC_TECHNIQUE != EMBER_TECHNIQUE_PT && has_environment())
      p.environment_weight = rho / (rho + environment_pdf(p.direction));
    if (SPEC_TECHNIQUE != EMBER_TECHNIQUE_PT && has_emission()) {
      vec3 o = (gf.index_from_world * vec4(p.origin, 1.0)).xyz;
      vec3 d = (gf.index_from_world * vec4(p.direction, 0.0)).xyz;
      p.emission_weight = rho / (rho + emission_pdf_solid_angle(o, d));
    }
  }
}

#endif
