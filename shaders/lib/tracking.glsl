// Delta (Woodcock) tracking over the per-brick majorants (estimators.md,
// "Distance sampling"): a brick DDA, tentative collisions at rate sigma_bar,
// real ones accepted with probability sigma_t / sigma_bar; bricks with
// sigma_bar = 0 cost one step. Invariant: sigma_bar >= every filtered sigma_t in
// the brick, or the sampled distances are biased.
#ifndef EMBER_TRACKING_GLSL
#define EMBER_TRACKING_GLSL
#include "lib/brick_grid.glsl"

Dda brick_dda_begin(vec3 o, vec3 d, float t_start) {
  return dda_begin(o, d, float(EMBER_BRICK_SIZE), 0.5, t_start, ivec3(0), ivec3(frame.grid.brick_dims) - 1);
}

// Samples the first real collision on [0, t_end]; returns t_end without collision.
float track_delta(vec3 o, vec3 d, float t_end, inout Rng rng, inout uint steps, out bool collided) {
  collided = false;
  Dda s = brick_dda_begin(o, d, 0.0);
  float tau = sample_exponential(rng_next(rng));  // optical depth left to the next tentative collision
  uint budget = frame.max_steps;
  while (brick_inside(s.cell) && s.t < t_end && budget > 0u) {
    float tb = min(dda_piece_end(s), t_end);
    float m = brick_headers[brick_index(s.cell)].sigma_t_majorant;
    float ta = s.t;
    while (m > 0.0 && budget > 0u) {
      --budget;
      float dt = tau / m;
      if (dt >= tb - ta) {
        tau = max(tau - m * (tb - ta), 0.0);
        break;
      }
      ta += dt;
      ++steps;
      float sigma_t = grid_sigma_t(o + ta * d);
      if (rng_next(rng) * m < sigma_t) {
        collided = true;
        return ta;
      }
      tau = sample_exponential(rng_next(rng));
    }
    dda_advance(s);
    ++steps;
  }
  return t_end;
}

// Majorant optical depth int_0^t_end sigma_bar, at brick granularity.
float majorant_optical_depth(vec3 o, vec3 d, float t_end) {
  Dda s = brick_dda_begin(o, d, 0.0);
  float depth = 0.0;
  while (brick_inside(s.cell) && s.t < t_end) {
    float tb = min(dda_piece_end(s), t_end);
    depth += brick_headers[brick_index(s.cell)].sigma_t_majorant * (tb - s.t);
    dda_advance(s);
  }
  return depth;
}

#endif
