// Delta (Woodcock) tracking over the per-brick majorants (estimators.md,
// "Distance sampling"): a brick DDA, tentative collisions at rate sigma_bar,
// real ones accepted with probability sigma_t / sigma_bar; bricks with
// sigma_bar = 0 cost one step. Invariant: sigma_bar >= every filtered sigma_t in
// the brick, or the sampled distances are biased.
#ifndef EMBER_TRACKING_GLSL
#define EMBER_TRACKING_GLSL
#include "lib/velocity.glsl"

// The part of the ray piece [ta, tb] inside brick `cell` where filtered sigma_t can
// be non-zero (BrickHeader.active_box); empty (x >= y) when there is none.
vec2 brick_active_span(BrickHeader h, ivec3 cell, vec3 o, vec3 d, float ta, float tb) {
  uint b = SPEC_FILTER == EMBER_FILTER_NEAREST ? h.active_box.x : h.active_box.y;
  vec3 base = vec3(cell * EMBER_BRICK_SIZE) - 0.5;
  vec3 lo = base + 0.5 * vec3(uvec3(b, b >> 5u, b >> 10u) & 31u);
  vec3 hi = base + 0.5 * vec3(uvec3(b >> 15u, b >> 20u, b >> 25u) & 31u);
  return clip_to_box(o, d, lo, hi, ta, tb);
}

// The part of the piece [ta, tb] where sigma_t can be non-zero (a velocity
// cell's is the whole piece). `o` is the walk's own ray origin.
vec2 walk_active_span(BrickWalk w, BrickHeader h, vec3 o, vec3 d, float ta, float tb) {
  if (has_velocity()) return vec2(ta, tb);
  return brick_active_span(h, w.dda.cell, o, d, ta, tb);
}

// A walk stopped by max_steps returns as if nothing more were there (biased):
// counted, so the render reports it (only extreme majorant-to-density contrasts get there).
void tracking_count_cut() { atomicAdd(counters[EMBER_COUNTER_CUT_SEGMENTS], 1u); }

// A static walk reads each lookup through the brick it tracks (clamped to its
// apron), so sigma_t never exceeds that brick's majorant. A velocity-blurred
// walk reads the static field at the shifted position through whichever brick
// holds it; the cell's majorant bounds its swept box (padded 1e-3 voxels), which a
// position rounded across the cell's face far from the origin could leave.
// Tracking is biased where sigma_t exceeds the majorant, so such lookups are
// counted, as cut walks are (the render reports them; tests require none).
void tracking_check_majorant(float sigma_t, float m) {
  if (has_velocity() && sigma_t > m) atomicAdd(counters[EMBER_COUNTER_ABOVE_MAJORANT], 1u);
}

// Samples the first real collision on [0, t_end]; returns t_end without
// collision. `origin` receives the origin of the ray whose static field the
// collision's lookups read: o, or with velocity blur o shifted by the cell it
// lies in. The field at the collision is the static one at origin + t d, the
// very expression tracking accepted it at (so sigma_t > 0 there, bit for bit).
// `first` draws the first tentative collision (its optical depth, its acceptance:
// a pair of the path's sequence); later ones draw from `rng`'s stream.
float track_delta(vec3 o, vec3 d, float t_end, vec2 first, inout Rng rng, inout uint steps, out bool collided,
                  out vec3 origin) {
  collided = false;
  origin = o;
  BrickWalk s = walk_begin(o, d, 0.0);
  float tau = sample_exponential(first.x);  // optical depth left to the next tentative collision
  float u_accept = first.y;
  uint budget = frame.max_steps;
  while (walk_going(s, t_end)) {
    BrickHeader h = walk_header(s);
    vec3 os = walk_origin(s, o);
    float m = h.sigma_t_majorant;
    // sigma_t is 0 outside the active box: tentative collisions only inside it.
    vec2 piece = m > 0.0 ? walk_active_span(s, h, os, d, walk_start(s), min(walk_end(s), t_end)) : vec2(0.0);
    float ta = piece.x, tb = piece.y;
    if (ta >= tb) m = 0.0;
    while (m > 0.0) {
      if (budget == 0u) {
        tracking_count_cut();
        return t_end;
      }
      --budget;
      float dt = tau / m;
      if (dt >= tb - ta) {
        tau = max(tau - m * (tb - ta), 0.0);
        break;
      }
      ta += dt;
      ++steps;
      float sigma_t = walk_sigma_t(s, h, os + ta * d);
      tracking_check_majorant(sigma_t, m);
      if (u_accept * m < sigma_t) {
        collided = true;
        origin = os;
        return ta;
      }
      tau = sample_exponential(rng_next(rng));
      u_accept = rng_next(rng);
    }
    walk_advance(s);
    ++steps;
  }
  return t_end;
}

// Majorant optical depth int_0^t_end sigma_bar, at brick granularity.
float majorant_optical_depth(vec3 o, vec3 d, float t_end) {
  BrickWalk s = walk_begin(o, d, 0.0);
  float depth = 0.0;
  while (walk_going(s, t_end)) {
    float tb = min(walk_end(s), t_end);
    depth += walk_header(s).sigma_t_majorant * (tb - walk_start(s));
    walk_advance(s);
  }
  return depth;
}

#endif
