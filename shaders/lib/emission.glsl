// Emission collected on one segment by the point, line or combined estimator
// (estimators.md, "Collecting emission along one segment").
//
// The combined weight u(s) is piecewise constant: one value per piece, where the
// pieces are the filter's lattice cells cut by brick boundaries over the whole
// ray [0, d]. It depends only on the ray, never on the sampled t, so every choice
// is unbiased, and (1 - u) k_e stays a polynomial per piece: the line integral is
// exact (nearest: constant per voxel; trilinear: cubic along the ray, integrated
// exactly by 2-point Gauss-Legendre).
#ifndef EMBER_EMISSION_GLSL
#define EMBER_EMISSION_GLSL
#include "lib/tracking.glsl"

const float EMBER_GAUSS_HALF = 0.28867513459481287;  // 1 / (2 sqrt 3): nodes at mid +- len * this

float combined_weight(float majorant_depth_to_exit, float sigma_t_mid, float voxel_length) {
  if (SPEC_COMBINED_WEIGHT == EMBER_WEIGHT_MAJORANT) return 1.0 - exp(-majorant_depth_to_exit);
  return 1.0 - exp(-sigma_t_mid * voxel_length);
}

// Returns int_0^{s_end} (1 - u(s)) k_e(s) ds (u = 0 for the line estimator) and,
// in u_end, the weight of the piece that contains s_end.
vec3 line_integral(vec3 o, vec3 d, float s_end, float d_exit, float majorant_depth_total,
                   inout uint steps, out float u_end) {
  const bool weighted = SPEC_ESTIMATOR == EMBER_ESTIMATOR_COMBINED;
  const float offset = SPEC_FILTER == EMBER_FILTER_NEAREST ? 0.5 : 0.0;
  float voxel_length = 1.0 / length(d);  // world length of one index unit along the ray
  vec3 sum = vec3(0.0);
  u_end = 0.0;
  float depth_before = 0.0;  // majorant optical depth from 0 to the current brick's entry
  Dda b = brick_dda_begin(o, d, 0.0);
  while (brick_inside(b.cell) && b.t < s_end) {
    float brick_end = min(dda_piece_end(b), d_exit);
    BrickHeader h = brick_headers[brick_index(b.cell)];
    if (h.emission_bound > 0.0) {
      ivec3 lo = b.cell * EMBER_BRICK_SIZE - (SPEC_FILTER == EMBER_FILTER_NEAREST ? 0 : 1);
      ivec3 hi = b.cell * EMBER_BRICK_SIZE + (EMBER_BRICK_SIZE - 1);
      Dda v = dda_begin(o, d, 1.0, offset, b.t, lo, hi);
      while (v.t < s_end && v.t < brick_end) {
        float piece_end = min(dda_piece_end(v), brick_end);  // the full piece, independent of s_end
        float len = min(piece_end, s_end) - v.t;
        float mid = 0.5 * (v.t + piece_end);
        ++steps;
        vec3 k_e_integral;
        float sigma_t_mid;
        if (SPEC_FILTER == EMBER_FILTER_NEAREST) {
          vec4 value = voxel_all(v.cell);
          k_e_integral = value.yzw * len;
          sigma_t_mid = value.x;
        } else {
          vec4 corner[8];
          for (uint k = 0u; k < 8u; ++k)
            corner[k] = voxel_all(v.cell + ivec3(k & 1u, (k >> 1u) & 1u, (k >> 2u) & 1u));
          float m_int = v.t + 0.5 * len;
          vec3 f1 = o + (m_int - len * EMBER_GAUSS_HALF) * d - vec3(v.cell);
          vec3 f2 = o + (m_int + len * EMBER_GAUSS_HALF) * d - vec3(v.cell);
          vec3 fm = o + mid * d - vec3(v.cell);
          vec3 k1 = vec3(0.0), k2 = vec3(0.0);
          sigma_t_mid = 0.0;
          for (uint k = 0u; k < 8u; ++k) {
            k1 += trilinear_weight(f1, k) * corner[k].yzw;
            k2 += trilinear_weight(f2, k) * corner[k].yzw;
            sigma_t_mid += trilinear_weight(fm, k) * corner[k].x;
          }
          k_e_integral = 0.5 * len * (k1 + k2);
        }
        float u = 0.0;
        if (weighted) {
          float depth_to_exit = max(majorant_depth_total - depth_before - h.sigma_t_majorant * (mid - b.t), 0.0);
          u = combined_weight(depth_to_exit, sigma_t_mid, voxel_length);
        }
        sum += (1.0 - u) * k_e_integral;
        u_end = u;
        if (piece_end >= s_end) break;
        dda_advance(v);
      }
    }
    depth_before += h.sigma_t_majorant * (brick_end - b.t);
    dda_advance(b);
  }
  return sum;
}

// Emission estimate for the segment [0, t] of a ray that leaves the grid at d_exit;
// `collided` says t is a real collision (t < d_exit).
vec3 segment_emission(vec3 o, vec3 d, float t, bool collided, float d_exit, inout uint steps) {
  if (SPEC_ESTIMATOR == EMBER_ESTIMATOR_POINT) {
    if (!collided) return vec3(0.0);
    vec4 value = grid_all(o + t * d);
    return value.yzw / value.x;  // sigma_t > 0 at an accepted collision
  }
  float depth_total = 0.0;
  if (SPEC_ESTIMATOR == EMBER_ESTIMATOR_COMBINED && SPEC_COMBINED_WEIGHT == EMBER_WEIGHT_MAJORANT)
    depth_total = majorant_optical_depth(o, d, d_exit);
  float u_end;
  vec3 E = line_integral(o, d, t, d_exit, depth_total, steps, u_end);
  if (SPEC_ESTIMATOR == EMBER_ESTIMATOR_COMBINED && collided) {
    vec4 value = grid_all(o + t * d);
    E += u_end * value.yzw / value.x;
  }
  return E;
}

#endif
