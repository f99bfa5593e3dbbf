// Next-event estimation toward volume emission (estimators.md, "Next-event
// techniques as solid-angle techniques"): the emission distribution p_V
// (alias table over brick power, uniform inside a brick's region), its solid-angle
// marginal p_e(w) by an exact DDA over the bricks, and shadow transmittance by
// ratio tracking (nee) or delta tracking (nee-rr).
#ifndef EMBER_NEXT_EVENT_GLSL
#define EMBER_NEXT_EVENT_GLSL
#include "lib/tracking.glsl"

// Dense brick index (x fastest over the table) drawn from the alias table with two 32-bit uniforms; its
// probability is exactly what BrickHeader.emission_pdf holds (times the volume).
uint emission_sample_brick(uvec2 bits) {
  AliasSlot s = emission_slot(alias_slot(frame.emission_brick_count, bits.x));
  return alias_choose(s.own, s.alias, s.threshold, bits.y);
}

ivec3 brick_coord(uint index) {
  uvec3 d = frame.grid.brick_dims;
  return ivec3(index % d.x, (index / d.x) % d.y, index / (d.x * d.y));
}

// Brick coordinate of entry `index` of the emission alias table: a dense brick
// index over the table, or with velocity blur over the velocity cells.
ivec3 emission_brick_coord(uint index) { return has_velocity() ? velocity_cell_coord(index) : brick_coord(index); }

// p_V in the region of brick (or velocity cell) c, per world volume; c inside the table (the cells).
float emission_pdf_at(ivec3 c) { return has_velocity() ? velocity_cell(c).emission_pdf : brick_at(c).emission_pdf; }

// A point y ~ p_V in local index space from two uniform words (the brick) and
// u (the point in its region); `brick` receives its entry (emission_brick_coord).
vec3 emission_sample_point(uvec2 bits, vec3 u, out uint brick) {
  brick = emission_sample_brick(bits);
  return vec3(emission_brick_coord(brick) * EMBER_BRICK_SIZE) - 0.5 + float(EMBER_BRICK_SIZE) * u;
}

// The bricks (with velocity blur: the velocity cells) p_V is defined over, along a ray.
Dda emission_dda_begin(vec3 o, vec3 d) {
  if (!has_velocity()) return brick_dda_begin(o, d, 0.0);
  return dda_begin(o, d, float(EMBER_BRICK_SIZE), 0.5, 0.0, frame.velocity.cell_min,
                   frame.velocity.cell_min + ivec3(frame.velocity.cell_dims) - 1);
}
bool emission_cell_inside(ivec3 c) { return has_velocity() ? velocity_cell_inside(c) : brick_inside(c); }

// p_e(w): solid-angle density of emission sampling from local index point o
// along local direction d (world distances), sum over the bricks crossed of
// p_b (r_out^3 - r_in^3) / 3 (1/sr).
float emission_pdf_solid_angle(vec3 o, vec3 d) {
  vec2 span = grid_clip(o, d);
  if (!(span.x < span.y)) return 0.0;
  vec3 entry = o + span.x * d;
  Dda b = emission_dda_begin(entry, d);
  float pdf = 0.0;
  float t_end = span.y - span.x;
  while (emission_cell_inside(b.cell) && b.t < t_end) {
    float tb = min(dda_piece_end(b), t_end);
    float p_b = emission_pdf_at(b.cell);
    if (p_b > 0.0) {
      float r0 = span.x + b.t, r1 = span.x + tb;
      pdf += p_b * (r1 * r1 * r1 - r0 * r0 * r0) * (1.0 / 3.0);
    }
    dda_advance(b);
  }
  return pdf;
}

// Ratio tracking's weight below which a shadow ray plays roulette (docs/design.md).
const float EMBER_SHADOW_ROULETTE_T = 0.1;

// Transmittance from local o along local d over world distance [0, r]. `first`:
// the first free flight and the first draw after it (acceptance, or roulette),
// a pair of the path's sequence; later draws come from `rng`'s stream.
float shadow_transmittance(vec3 o, vec3 d, float r, vec2 first, inout Rng rng, inout uint steps) {
  vec2 span = grid_clip(o, d);
  float t1 = min(span.y, r);
  if (!(span.x < t1)) return 1.0;
  vec3 entry = o + span.x * d;
  float t_end = t1 - span.x;
  if (SPEC_TECHNIQUE == EMBER_TECHNIQUE_NEE_RR) {
    bool collided;
    vec3 collision_origin;
    track_delta(entry, d, t_end, first, rng, steps, collided, collision_origin);
    return collided ? 0.0 : 1.0;
  }
  // Ratio tracking: product of the null-collision probabilities at tentative collisions.
  float T = 1.0;
  float u_flight = first.x, u_roulette = first.y;
  BrickWalk s = walk_begin(entry, d, 0.0);
  uint budget = frame.max_steps;
  while (walk_going(s, t_end) && T > 0.0) {
    BrickHeader h = walk_header(s);
    vec3 os = walk_origin(s, entry);
    float m = h.sigma_t_majorant;
    vec2 piece = m > 0.0 ? walk_active_span(s, h, os, d, walk_start(s), min(walk_end(s), t_end)) : vec2(0.0);
    float ta = piece.x, tb = piece.y;
    if (ta >= tb) m = 0.0;
    while (m > 0.0) {
      if (budget == 0u) {
        tracking_count_cut();
        return T;
      }
      --budget;
      ta += sample_exponential(u_flight) / m;
      u_flight = rng_next(rng);
      if (ta >= tb) break;
      ++steps;
      float sigma_t = walk_sigma_t(s, h, os + ta * d);
      tracking_check_majorant(sigma_t, m);
      T *= max(0.0, 1.0 - sigma_t / m);
      if (T < EMBER_SHADOW_ROULETTE_T && T > 0.0) {
        // Roulette on a faint shadow ray: it goes on at weight EMBER_SHADOW_ROULETTE_T
        // with probability T / EMBER_SHADOW_ROULETTE_T (unbiased), else it is dark.
        if (u_roulette * EMBER_SHADOW_ROULETTE_T >= T) return 0.0;
        u_roulette = rng_next(rng);
        T = EMBER_SHADOW_ROULETTE_T;
      }
    }
    walk_advance(s);
  }
  return T;
}

#endif
