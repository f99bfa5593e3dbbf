// Emission collected on one segment by the point, line or combined estimator
// (estimators.md, "Collecting emission along one segment").
//
// Pieces: the filter's lattice cells (nearest: voxels; trilinear: cells between
// voxel centres) cut by brick boundaries, over the whole ray [0, d]. On one
// piece sigma_t and k_e are polynomials in s (constant, or cubic for
// trilinear), so 2-point Gauss-Legendre integrates them exactly.
//
// The combined estimator's weight u (and the residual form's g) is constant per
// piece, evaluated at the midpoint of the *full* piece: it depends only on the
// ray, never on the sampled t, so every choice is unbiased, and (1 - u) k_e and
// k_e - sigma_t g stay polynomials per piece, integrated exactly.
//
// Emission where sigma_t = 0 (flames outside the smoke, a temperature offset,
// quantisation rounding a small sigma_t to 0): no collision can happen there,
// so a point term u k_e / sigma_t at collisions never sees it. Its expectation
// is int u k_e T over {sigma_t > 0} only, and the estimator is unbiased exactly
// when u = 0 wherever sigma_t = 0. The point estimator is therefore the
// combined one with u = [sigma_t > 0] (a collision estimator where collisions
// can happen, the track-length one where they cannot), and the majorant
// weight is multiplied by [sigma_t > 0]. The indicator is per piece: on one
// piece sigma_t is 0 or a polynomial that is 0 at isolated points only. Only
// bricks flagged EMBER_BRICK_VACUUM_EMISSION can hold such pieces with k_e > 0.
// The local weight 1 - exp(-sigma_t(mid) h) and the residual form already
// satisfy this (the residual one for any g: k_e - sigma_t g = k_e there).
#ifndef EMBER_EMISSION_GLSL
#define EMBER_EMISSION_GLSL
#include "lib/tracking.glsl"

const float EMBER_GAUSS_HALF = 0.28867513459481287;  // 1 / (2 sqrt 3): nodes at mid +- len * this

// The filtered field on one lattice cell: the voxel (nearest) or the 8 corners (trilinear).
struct CellValues {
  ivec3 cell;
  vec4 corner[8];  // (sigma_t, k_e.rgb); nearest uses corner[0]
};

// The values of lattice cell `cell` of brick b's region (header h): one block,
// no neighbour (the apron holds the corners beyond the brick's own voxels).
CellValues cell_fetch(BrickHeader h, ivec3 b, ivec3 cell) {
  CellValues c;
  c.cell = cell;
  uint base = brick_apron_index(apron_position(b, cell));
  if (SPEC_FILTER == EMBER_FILTER_NEAREST) {
    c.corner[0] = brick_voxel_all(h, base);
  } else {
    for (uint k = 0u; k < 8u; ++k) c.corner[k] = brick_voxel_all(h, base + EMBER_CORNER_OFFSET[k]);
  }
  return c;
}

// Whether every value the cell holds is 0 (sigma_t and k_e vanish on it).
bool cell_is_empty(CellValues c) {
  if (SPEC_FILTER == EMBER_FILTER_NEAREST) return all(equal(c.corner[0], vec4(0.0)));
  bool empty = true;
  for (uint k = 0u; k < 8u; ++k) empty = empty && all(equal(c.corner[k], vec4(0.0)));
  return empty;
}

vec4 cell_eval(CellValues c, vec3 p) {
  if (SPEC_FILTER == EMBER_FILTER_NEAREST) return c.corner[0];
  vec3 f = p - vec3(c.cell);
  vec4 s = vec4(0.0);
  for (uint k = 0u; k < 8u; ++k) s += trilinear_weight(f, k) * c.corner[k];
  return s;
}

// Exact integral of (sigma_t, k_e.rgb) over the ray piece [a, b] inside the cell.
vec4 cell_integral(CellValues c, vec3 o, vec3 d, float a, float b) {
  float len = b - a;
  if (SPEC_FILTER == EMBER_FILTER_NEAREST) return c.corner[0] * len;
  float m = 0.5 * (a + b);
  return 0.5 * len * (cell_eval(c, o + (m - len * EMBER_GAUSS_HALF) * d) + cell_eval(c, o + (m + len * EMBER_GAUSS_HALF) * d));
}

const float EMBER_CELL_OFFSET = SPEC_FILTER == EMBER_FILTER_NEAREST ? 0.5 : 0.0;

// The lattice cells a brick's region touches.
Dda cell_dda_begin(vec3 o, vec3 d, ivec3 brick, float t_start) {
  ivec3 lo = brick * EMBER_BRICK_SIZE - (SPEC_FILTER == EMBER_FILTER_NEAREST ? 0 : 1);
  ivec3 hi = brick * EMBER_BRICK_SIZE + (EMBER_BRICK_SIZE - 1);
  return dda_begin(o, d, 1.0, EMBER_CELL_OFFSET, t_start, lo, hi);
}

// The lattice cells of the walk's current piece from t_start on (along the
// shifted ray `os` with velocity, whose cells may lie in any static brick).
Dda walk_cell_dda_begin(BrickWalk w, vec3 os, vec3 d, float t_start) {
  if (!has_velocity()) return cell_dda_begin(os, d, walk_cell(w), t_start);
  return dda_begin(os, d, 1.0, EMBER_CELL_OFFSET, t_start, ivec3(-EMBER_WALK_UNBOUNDED), ivec3(EMBER_WALK_UNBOUNDED));
}

// The values of lattice cell `cell` of the walk's current piece (header h):
// through the piece's brick, or with velocity through a static brick whose
// block holds all of the cell's voxels (nearest: the voxel's own brick;
// trilinear: the brick whose lattice cells [8b - 1, 8b + 7] hold it), empty outside the table.
// With velocity, the static brick the last fetch read and its header:
// consecutive lattice cells of a shifted ray mostly lie in one, so the table
// lookup (node, then header) is skipped for them. The table does not change
// during a dispatch, so the cache holds across the invocation's walks.
ivec3 walk_fetch_brick = ivec3(-2147483647);
BrickHeader walk_fetch_header;
CellValues walk_cell_fetch(BrickWalk w, BrickHeader h, ivec3 cell) {
  if (!has_velocity()) return cell_fetch(h, walk_cell(w), cell);
  ivec3 b = (SPEC_FILTER == EMBER_FILTER_NEAREST ? cell : cell + 1) >> 3;
  if (any(notEqual(b, walk_fetch_brick))) {
    walk_fetch_brick = b;
    walk_fetch_header = brick_inside(b) ? brick_at(b) : empty_brick_header();
  }
  // A brick without voxels holds value_min throughout its block (apron
  // included): no loads. Dilated cells meet many such (empty) bricks.
  if (walk_fetch_header.voxel_block == EMBER_BRICK_NO_VOXELS) {
    CellValues c;
    c.cell = cell;
    for (uint k = 0u; k < 8u; ++k) c.corner[k] = walk_fetch_header.value_min;
    return c;
  }
  return cell_fetch(walk_fetch_header, b, cell);
}

// Start of the current cell along the ray (the DDA may have begun inside it).
float dda_cell_entry(Dda s) {
  float e = -EMBER_FAR;
  for (int a = 0; a < 3; ++a)
    if (s.step_dir[a] != 0) e = max(e, s.t_next[a] - s.t_delta[a]);
  return e;
}

bool brick_vacuum_emission(BrickHeader h) {
  return ((SPEC_FILTER == EMBER_FILTER_NEAREST ? h.active_box.x : h.active_box.y) & EMBER_BRICK_VACUUM_EMISSION) != 0u;
}

// Whether filtered sigma_t is not identically 0 on the full piece [a, b]. Along a
// ray in one cell sigma_t is a cubic >= 0, whose interior zeros are double, so
// it vanishes at two interior points only if it vanishes on the whole piece.
bool piece_has_density(CellValues c, vec3 o, vec3 d, float a, float b) {
  if (SPEC_FILTER == EMBER_FILTER_NEAREST) return c.corner[0].x > 0.0;
  float lo = c.corner[0].x, hi = c.corner[0].x;
  for (uint k = 1u; k < 8u; ++k) lo = min(lo, c.corner[k].x), hi = max(hi, c.corner[k].x);
  if (hi <= 0.0) return false;
  if (lo > 0.0) return true;
  float m = 0.5 * (a + b), h = (b - a) * EMBER_GAUSS_HALF;
  return cell_eval(c, o + (m - h) * d).x > 0.0 || cell_eval(c, o + (m + h) * d).x > 0.0;
}

float combined_weight(float majorant_depth_to_exit, float sigma_t_mid, float voxel_length) {
  if (SPEC_COMBINED_WEIGHT == EMBER_WEIGHT_MAJORANT) return 1.0 - exp(-majorant_depth_to_exit);
  return 1.0 - exp(-sigma_t_mid * voxel_length);
}

// Returns int_0^{s_end} (1 - u(s)) k_e(s) ds and, in u_end, the weight of the
// piece that contains s_end. u = 0 for the line estimator; for the point
// estimator u = [sigma_t > 0], so only flagged bricks are walked.
vec3 line_integral(vec3 o, vec3 d, float s_end, float d_exit, float majorant_depth_total,
                   inout uint steps, out float u_end) {
  const bool weighted = SPEC_ESTIMATOR == EMBER_ESTIMATOR_COMBINED;
  const bool point = SPEC_ESTIMATOR == EMBER_ESTIMATOR_POINT;
  // Weights that must vanish where sigma_t does (the local and line ones do by themselves).
  const bool density_gated = point || (weighted && SPEC_COMBINED_WEIGHT == EMBER_WEIGHT_MAJORANT);
  float voxel_length = 1.0 / length(d);  // world length of one index unit along the ray
  vec3 sum = vec3(0.0);
  u_end = 0.0;
  float depth_before = 0.0;  // majorant optical depth from 0 to the current brick's entry
  BrickWalk b = walk_begin(o, d, 0.0);
  while (walk_going(b, s_end)) {
    float brick_start = walk_start(b);
    float brick_end = min(walk_end(b), d_exit);
    BrickHeader h = walk_header(b);
    vec3 os = walk_origin(b, o);
    bool gate = density_gated && has_vacuum_emission() && brick_vacuum_emission(h);
    if (h.emission_bound > 0.0 && (!point || gate)) {
      Dda v = walk_cell_dda_begin(b, os, d, brick_start);
      while (v.t < s_end && v.t < brick_end) {
        float piece_end = min(dda_piece_end(v), brick_end);  // the full piece, independent of s_end
        float mid = 0.5 * (v.t + piece_end);
        ++steps;
        CellValues c = walk_cell_fetch(b, h, v.cell);
        float u = point ? 1.0 : 0.0;
        if (weighted) {
          float depth_to_exit = max(majorant_depth_total - depth_before - h.sigma_t_majorant * (mid - brick_start), 0.0);
          float sigma_t_mid = SPEC_COMBINED_WEIGHT == EMBER_WEIGHT_LOCAL ? cell_eval(c, os + mid * d).x : 0.0;
          u = combined_weight(depth_to_exit, sigma_t_mid, voxel_length);
        }
        if (gate && !piece_has_density(c, os, d, v.t, piece_end)) u = 0.0;
        // u = 1 (the point estimator where there is density) leaves nothing to integrate.
        if (u < 1.0) sum += (1.0 - u) * cell_integral(c, os, d, v.t, min(piece_end, s_end)).yzw;
        u_end = u;
        if (piece_end >= s_end) break;
        dda_advance(v);
      }
    }
    depth_before += h.sigma_t_majorant * (brick_end - brick_start);
    walk_advance(b);
  }
  return sum;
}

// L~ at distance `dist` before the exit of a homogeneous span (sigma_t, k_e),
// given L~ at the exit: the emission-only radiance of that span plus what lies beyond.
vec3 coarse_radiance(vec4 value, float dist, vec3 beyond) {
  float st = value.x;
  if (st * dist < 1e-6) return value.yzw * dist + beyond * (1.0 - st * dist);
  float T = exp(-st * dist);
  return value.yzw / st * (1.0 - T) + T * beyond;
}

// The residual estimator's coarse model of the walk's current brick: the field
// at `mid`, the middle of the ray's span in it (any function of the ray alone
// keeps the estimator unbiased; its fit sets the variance). With point pairs,
// the voxel nearest `mid`, one load through the brick's own block, where the
// filtered value costs eight: the same error at 0.7-0.97x the time
// (docs/performance.md, "The coarse model from one voxel"). The exact walk,
// whose only error is the model's, and velocity cells (no static block of
// their own) keep the filtered value.
vec4 walk_coarse(BrickWalk w, BrickHeader h, vec3 mid, bool points) {
  if (!points || has_velocity()) return grid_all(mid);
  ivec3 b = walk_cell(w);
  ivec3 lo = EMBER_BRICK_SIZE * b - 1;
  ivec3 v = clamp(ivec3(floor(mid + 0.5)), lo, lo + EMBER_BRICK_SIZE + 1);
  return brick_voxel_all(h, brick_apron_index(apron_position(b, v)));
}

// Residual (control-variate) combined estimator:
//   E = g(t) [t < d] + int_0^{min(t,d)} (k_e - sigma_t g) ds,  g = L~ per piece.
// L~ needs the rest of the ray, so the ray is walked backwards from d: L~ is
// accumulated exactly by the recurrence over bricks, and the integral terms of
// pieces before min(t, d) are summed on the way.
//
// With `points` (integrator.residual_points) each brick's integral of
// k_e - sigma_t g is estimated instead of computed: it needs only to be
// unbiased given t, not exact. An antithetic pair of points, uniform on the
// brick's part before t (rng's stream, drawn after t), reads two lookups where
// the exact walk fetched every lattice cell (about 12 per brick crossed). The
// residual is small where the coarse model fits, and after a scattering event
// the path's own noise dwarfs what the pair adds (docs/performance.md,
// "Residual integrals from point pairs"). g on such a brick is the coarse L~ at
// each point (not per piece), and g(t) at a collision in it is the same
// function of position, so the control variate still cancels in expectation.
vec3 residual_estimate(vec3 o, vec3 d, float t, bool collided, float d_exit, bool points, inout Rng rng,
                       inout uint steps) {
  float s_end = collided ? t : d_exit;
  vec3 o_r = o + d_exit * d;  // reverse ray: r = d_exit - s
  vec3 d_r = -d;
  vec3 beyond = vec3(0.0);    // L~ at the current brick's exit (forward direction)
  vec3 sum = vec3(0.0), g_end = vec3(0.0);
  float r_start = d_exit - s_end;  // pieces at r < r_start lie beyond the sampled t
  BrickWalk b = walk_begin(o_r, d_r, 0.0);
  while (walk_going(b, d_exit)) {
    float r_a = walk_start(b), r_b = min(walk_end(b), d_exit);
    BrickHeader h = walk_header(b);
    vec3 os = walk_origin(b, o_r);
    bool occupied = h.emission_bound > 0.0 || h.sigma_t_majorant > 0.0;
    vec4 coarse = occupied ? walk_coarse(b, h, os + 0.5 * (r_a + r_b) * d_r, points) : vec4(0.0);
    if (r_b > r_start && occupied && points) {
      float r0 = max(r_a, r_start), len = r_b - r0;
      float u = rng_next(rng);
      float r1 = r0 + u * len, r2 = r_b - u * len;
      vec3 g1 = coarse_radiance(coarse, r1 - r_a, beyond), g2 = coarse_radiance(coarse, r2 - r_a, beyond);
      steps += 2u;
      vec4 v1 = walk_all(b, h, os + r1 * d_r), v2 = walk_all(b, h, os + r2 * d_r);
      sum += (0.5 * len) * (v1.yzw - v1.x * g1 + v2.yzw - v2.x * g2);
      if (r_start >= r_a) g_end = coarse_radiance(coarse, r_start - r_a, beyond);  // this brick holds s_end
    } else if (r_b > r_start && occupied) {
      float r0 = max(r_a, r_start);
      Dda v = walk_cell_dda_begin(b, os, d_r, r0);
      while (v.t < r_b) {
        float piece_lo = max(r_a, min(dda_cell_entry(v), v.t));  // the full piece, in r
        float piece_hi = min(dda_piece_end(v), r_b);
        float mid_r = 0.5 * (piece_lo + piece_hi);
        vec3 g = coarse_radiance(coarse, mid_r - r_a, beyond);
        ++steps;
        CellValues c = walk_cell_fetch(b, h, v.cell);
        vec4 I = cell_integral(c, os, d_r, v.t, piece_hi);  // over the part before s_end
        sum += I.yzw - g * I.x;
        if (v.t <= r_start) g_end = g;  // this piece holds s_end
        dda_advance(v);
      }
    }
    beyond = coarse_radiance(coarse, r_b - r_a, beyond);
    walk_advance(b);
  }
  return sum + (collided ? g_end : vec3(0.0));
}

// Whether a segment after `depth` scattering events has its residual integrated by point pairs.
bool residual_points_on_segment(uint depth) {
  return frame.residual_points == EMBER_RESIDUAL_POINTS_EVERYWHERE ||
         (frame.residual_points == EMBER_RESIDUAL_POINTS_AFTER_SCATTERING && depth > 0u);
}

// Emission estimate for the segment [0, t] of a ray that leaves the grid at d_exit;
// `collided` says t is a real collision (t < d_exit), whose field is the static
// one at collision_origin + t d (track_delta's origin: o without velocity blur).
// `residual_points`: the residual form estimates each brick from a pair of points (residual_estimate).
vec3 segment_emission(vec3 o, vec3 d, float t, bool collided, vec3 collision_origin, float d_exit, bool residual_points,
                      inout Rng rng, inout uint steps) {
  if (SPEC_ESTIMATOR == EMBER_ESTIMATOR_POINT) {
    vec3 E = vec3(0.0);
    if (collided) {
      vec4 value = grid_all(collision_origin + t * d);
      E = value.yzw / value.x;  // sigma_t > 0 at an accepted collision
    }
    if (has_vacuum_emission()) {  // the emission no collision can reach, by the line integral
      float u_end;
      E += line_integral(o, d, t, d_exit, 0.0, steps, u_end);
    }
    return E;
  }
  if (SPEC_ESTIMATOR == EMBER_ESTIMATOR_COMBINED && SPEC_COMBINED_WEIGHT == EMBER_WEIGHT_RESIDUAL)
    return residual_estimate(o, d, t, collided, d_exit, residual_points, rng, steps);
  float depth_total = 0.0;
  if (SPEC_ESTIMATOR == EMBER_ESTIMATOR_COMBINED && SPEC_COMBINED_WEIGHT == EMBER_WEIGHT_MAJORANT)
    depth_total = majorant_optical_depth(o, d, d_exit);
  float u_end;
  vec3 E = line_integral(o, d, t, d_exit, depth_total, steps, u_end);
  if (SPEC_ESTIMATOR == EMBER_ESTIMATOR_COMBINED && collided) {
    vec4 value = grid_all(collision_origin + t * d);
    E += u_end * value.yzw / value.x;
  }
  return E;
}

#endif
