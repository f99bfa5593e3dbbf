// Exact emission-absorption integration along a ray, for volumes that do not
// scatter: L = int_0^d k_e(s) T(s) ds + T(d) L_env, with no random decisions
// (the only noise left is the camera's pixel jitter).
//
// The ray is cut into the filter's lattice cells (as the line estimator does).
// Nearest: sigma_t and k_e are constant on a piece, so its contribution is
// closed form, T k_e (1 - e^{-tau}) / sigma_t. Trilinear: sigma_t and k_e are
// cubic polynomials in s on a piece (fitted through 4 points, so the depth
// tau(s) is a quartic in closed form); the piece is split in optical depth
// into sub-pieces of depth <= EMBER_EXACT_SUB_DEPTH (boundaries by safeguarded
// Newton on tau), each integrated by 3-point Gauss-Legendre with the exact
// depth to every node. Gauss-3 is exact to degree 5; with k_e
// cubic the first neglected terms are 20 dtau^3 k''' h^3 / 6! ... which bounds
// the relative error of a sub-piece by about 20 * 0.5^3 * 5e-7 ~ 1.3e-6
// (docs/design.md). The walk ends once what the rest of the ray could still
// add, T * emission_max * (remaining length), is below EMBER_EXACT_REL_TAIL of
// what it has collected (or T < 1e-30), so any density costs a bounded number
// of sub-pieces.
#ifndef EMBER_EXACT_GLSL
#define EMBER_EXACT_GLSL
#include "lib/emission.glsl"

const float EMBER_EXACT_SUB_DEPTH = 0.25;
const float EMBER_EXACT_T_MIN = 1e-30;
const float EMBER_EXACT_REL_TAIL = 1e-6;
const float EMBER_GAUSS3_NODE = 0.7745966692414834;  // sqrt(3/5)

// The filtered field on one piece as cubic polynomials in u = (s - a) / (e - a)
// in [0, 1]: value(u) = c[0] + c[1] u + c[2] u^2 + c[3] u^3, fitted through 4
// points (exact: trilinear is cubic along a line). Working in u keeps the
// relative precision of positions near the piece's start, where a dense
// piece's light comes from (float positions in index space would not).
struct CellPoly {
  vec4 c[4];
  float len;  // e - a, world units
};

CellPoly cell_poly(CellValues cv, vec3 o, vec3 d, float a, float e) {
  float len = e - a;
  vec4 v0 = cell_eval(cv, o + a * d), v1 = cell_eval(cv, o + (a + len / 3.0) * d);
  vec4 v2 = cell_eval(cv, o + (a + 2.0 * len / 3.0) * d), v3 = cell_eval(cv, o + e * d);
  // Newton divided differences at u = 0, 1/3, 2/3, 1, then the monomial form.
  vec4 d1 = 3.0 * (v1 - v0), d12 = 3.0 * (v2 - v1), d23 = 3.0 * (v3 - v2);
  vec4 d2 = 1.5 * (d12 - d1), d3 = 1.5 * (d23 - d12) - d2;
  CellPoly p;
  p.c[0] = v0;
  p.c[1] = d1 - d2 / 3.0 + (2.0 / 9.0) * d3;
  p.c[2] = d2 - d3;
  p.c[3] = d3;
  p.len = len;
  return p;
}

vec4 poly_value(CellPoly p, float u) { return p.c[0] + u * (p.c[1] + u * (p.c[2] + u * p.c[3])); }

// Optical depth from the piece's start to u (the integral of the sigma_t polynomial).
float poly_depth(CellPoly p, float u) {
  return p.len * u * (p.c[0].x + u * (p.c[1].x / 2.0 + u * (p.c[2].x / 3.0 + u * p.c[3].x / 4.0)));
}

// The end of the sub-piece that starts at ux: depth(uy) - depth(ux) ~ EMBER_EXACT_SUB_DEPTH,
// or 1 when the rest of the piece (depth_end = depth(1)) is no deeper than that.
float exact_sub_end(CellPoly p, float ux, float depth_x, float depth_end) {
  const float target = EMBER_EXACT_SUB_DEPTH;
  if (depth_end - depth_x <= 1.05 * target) return 1.0;
  float lo = ux, hi = 1.0;  // depth(lo) - depth_x <= target < depth(hi) - depth_x
  float sigma = max(poly_value(p, ux).x, 0.0) * p.len;
  float u = sigma > 0.0 ? min(ux + target / sigma, 0.5 * (ux + 1.0)) : 0.5 * (ux + 1.0);
  for (int it = 0; it < 40; ++it) {
    float f = poly_depth(p, u) - depth_x - target;
    if (f <= 0.0) lo = u; else hi = u;
    if (abs(f) < 0.05 * target) return u;  // a sub-piece within 5% of the target depth
    float s = poly_value(p, u).x * p.len;
    float next = s > 0.0 ? u - f / s : 0.5 * (lo + hi);
    u = (next > lo && next < hi) ? next : 0.5 * (lo + hi);
  }
  return lo > ux ? lo : hi;
}

// Adds the piece [a, e] of one lattice cell to (L, T).
void exact_piece(CellValues c, vec3 o, vec3 d, float a, float e, inout dvec3 L, inout double T) {
  if (SPEC_FILTER == EMBER_FILTER_NEAREST) {
    vec4 v = c.corner[0];
    float len = e - a, tau = v.x * len;
    // (1 - e^{-tau}) / sigma_t = len (1 - e^{-tau}) / tau; by its series below
    // tau = 0.05 (next term tau^5/720 < 5e-10), where 1 - exp(-tau) in float
    // would lose digits (GLSL has no expm1).
    float w = tau < 0.05 ? len * (1.0 - tau * (0.5 - tau * (1.0 / 6.0 - tau * (1.0 / 24.0 - tau / 120.0))))
                         : (1.0 - exp(-tau)) / v.x;
    L += T * dvec3(w * v.yzw);
    T *= double(exp(-tau));
    return;
  }
  CellPoly p = cell_poly(c, o, d, a, e);
  const float depth_end = poly_depth(p, 1.0);
  float ux = 0.0, depth_x = 0.0;
  for (int guard = 0; guard < 4096 && ux < 1.0 && T >= EMBER_EXACT_T_MIN; ++guard) {
    float uy = exact_sub_end(p, ux, depth_x, depth_end);
    float h = uy - ux, m = 0.5 * (ux + uy), r = 0.5 * h * EMBER_GAUSS3_NODE;
    float depth_y = poly_depth(p, uy);
    vec3 f0 = poly_value(p, m - r).yzw * exp(-(poly_depth(p, m - r) - depth_x));
    vec3 f1 = poly_value(p, m).yzw * exp(-(poly_depth(p, m) - depth_x));
    vec3 f2 = poly_value(p, m + r).yzw * exp(-(poly_depth(p, m + r) - depth_x));
    L += T * dvec3(0.5 * h * p.len * ((5.0 / 9.0) * (f0 + f2) + (8.0 / 9.0) * f1));
    T *= double(exp(-(depth_y - depth_x)));
    ux = uy;
    depth_x = depth_y;
  }
}

// Radiance emitted toward the ray's origin along [0, d_exit] in local index
// space (t in world units), and in T_out the transmittance through it.
vec3 exact_radiance(vec3 o, vec3 d, float d_exit, inout uint steps, out float T_out) {
  dvec3 L = dvec3(0.0);
  double T = 1.0;
  BrickWalk b = walk_begin(o, d, 0.0);
  while (walk_going(b, d_exit) && T >= EMBER_EXACT_T_MIN) {
    // Bound of what the rest of the ray can add: T * max k_e * remaining length.
    // With an environment the caller needs the full transmittance, so the walk
    // goes on (to T < 1e-30).
    double tail = T * double(frame.emission_max) * double(d_exit - walk_start(b));
    double collected = max(L.x, max(L.y, L.z));
    if (!has_environment() && collected > 0.0 && tail < double(EMBER_EXACT_REL_TAIL) * collected) {
      T_out = 0.0;
      return vec3(L);
    }
    float brick_end = min(walk_end(b), d_exit);
    BrickHeader h = walk_header(b);
    // A brick with majorant 0 and emission bound 0 changes neither L nor T.
    if (h.sigma_t_majorant > 0.0 || h.emission_bound > 0.0) {
      vec3 os = walk_origin(b, o);
      Dda v = walk_cell_dda_begin(b, os, d, walk_start(b));
      while (v.t < brick_end && T >= EMBER_EXACT_T_MIN) {
        float piece_end = min(dda_piece_end(v), brick_end);
        ++steps;
        CellValues c = walk_cell_fetch(b, h, v.cell);
        // With velocity the cell's bounds are the sweep's: many of its lattice cells read empty bricks.
        if (!has_velocity() || !cell_is_empty(c)) exact_piece(c, os, d, v.t, piece_end, L, T);
        dda_advance(v);
      }
    }
    walk_advance(b);
  }
  T_out = T < EMBER_EXACT_T_MIN ? 0.0 : float(T);
  return vec3(L);
}

#endif
