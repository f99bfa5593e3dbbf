// Velocity (Eulerian) blur (docs/design.md "Velocity blur"; host side
// volume/velocity_cells.h). At path time t the field is the static one
// advected back along the velocity, f_t(x) = f(x - v(x) t), the semi-Lagrangian
// step production renderers take, with v constant over each velocity cell (one
// brick of the lattice). Inside one cell the blurred field along a ray is the
// static field along the same ray shifted by -v t, so every walk here visits the
// static bricks of the shifted ray piece by piece (BrickWalk): tracking, line
// integrals, the residual and exact integrators run unchanged on those pieces,
// with the static majorants, active boxes and emission bounds, and stay exact.
// Without EMBER_EFFECT_VELOCITY a walk is the plain brick DDA (the same
// instructions as before this file).
#ifndef EMBER_VELOCITY_GLSL
#define EMBER_VELOCITY_GLSL
#include "lib/brick_grid.glsl"

bool has_velocity() { return has_effect(EMBER_EFFECT_VELOCITY); }

// The path's time (frames) that the walks of this invocation shift by: each
// stage sets it from PathState.time before its first lookup (velocity_begin_path).
float velocity_path_time = 0.0;
void velocity_begin_path(float time) { velocity_path_time = time; }

layout(buffer_reference, scalar, buffer_reference_align = 4) readonly buffer VelocityCellArray { VelocityCell c[]; };

bool velocity_cell_inside(ivec3 c) {
  ivec3 q = c - frame.velocity.cell_min;
  return all(greaterThanEqual(q, ivec3(0))) && all(lessThan(q, ivec3(frame.velocity.cell_dims)));
}

uint velocity_cell_index(ivec3 c) {
  uvec3 q = uvec3(c - frame.velocity.cell_min), n = frame.velocity.cell_dims;
  return q.x + n.x * (q.y + n.y * q.z);
}

// Brick coordinate of velocity cell `index` (x fastest over the cells).
ivec3 velocity_cell_coord(uint index) {
  uvec3 n = frame.velocity.cell_dims;
  return frame.velocity.cell_min + ivec3(index % n.x, (index / n.x) % n.y, index / (n.x * n.y));
}

// Cell c (inside the cells).
VelocityCell velocity_cell(ivec3 c) { return VelocityCellArray(frame.velocity.cells).c[velocity_cell_index(c)]; }

// What lookups in cell c subtract at the path's time (local index units); 0 outside the cells.
vec3 velocity_shift(ivec3 c) {
  if (!has_velocity() || !velocity_cell_inside(c)) return vec3(0.0);
  return velocity_cell(c).velocity * velocity_path_time;
}

// The blurred (sigma_t, k_e.rgb) at local index position p: the static field at
// p shifted by the velocity of the cell whose region holds p.
vec4 blurred_all(vec3 p) {
  if (!has_velocity()) return grid_all(p);
  return grid_all(p - velocity_shift(region_brick(p)));
}

// A brick the shifted ray meets outside the table: empty.
BrickHeader empty_brick_header() {
  return BrickHeader(EMBER_BRICK_NO_VOXELS, 0.0, 0.0, 0.0, vec4(0.0), vec4(0.0), uvec2(0u));
}

// The static bricks along a ray as the path sees the volume at its time: pieces
// [walk_start, walk_end] of the ray, each inside one static brick (walk_cell,
// walk_header) of the ray shifted by the current velocity cell's shift (origin
// walk_origin). Without velocity: the brick DDA over the table.
struct BrickWalk {
  Dda inner;        // static bricks along the shifted ray
  Dda outer;        // velocity cells along the ray (velocity only)
  vec3 shift;       // the current velocity cell's shift
  float outer_end;  // end of the current velocity cell's piece
};

const int EMBER_WALK_UNBOUNDED = 1 << 24;  // the shifted ray may start outside the table: its DDA is not clamped to it

void walk_enter_cell(inout BrickWalk w, vec3 o, vec3 d) {
  w.shift = velocity_shift(w.outer.cell);
  w.outer_end = dda_piece_end(w.outer);
  w.inner = dda_begin(o - w.shift, d, float(EMBER_BRICK_SIZE), 0.5, w.outer.t, ivec3(-EMBER_WALK_UNBOUNDED),
                      ivec3(EMBER_WALK_UNBOUNDED));
}

BrickWalk walk_begin(vec3 o, vec3 d, float t_start) {
  BrickWalk w;
  w.shift = vec3(0.0);
  w.outer_end = EMBER_FAR;
  if (!has_velocity()) {
    w.inner = brick_dda_begin(o, d, t_start);
    return w;
  }
  w.outer = dda_begin(o, d, float(EMBER_BRICK_SIZE), 0.5, t_start, frame.velocity.cell_min,
                      frame.velocity.cell_min + ivec3(frame.velocity.cell_dims) - 1);
  walk_enter_cell(w, o, d);
  return w;
}

// Whether the walk has a piece starting before t_end.
bool walk_going(BrickWalk w, float t_end) {
  if (!has_velocity()) return brick_inside(w.inner.cell) && w.inner.t < t_end;
  return velocity_cell_inside(w.outer.cell) && w.inner.t < t_end;
}

ivec3 walk_cell(BrickWalk w) { return w.inner.cell; }
float walk_start(BrickWalk w) { return w.inner.t; }
float walk_end(BrickWalk w) { return has_velocity() ? min(dda_piece_end(w.inner), w.outer_end) : dda_piece_end(w.inner); }
// Origin of the ray the current piece's lookups read the static field along.
vec3 walk_origin(BrickWalk w, vec3 o) { return has_velocity() ? o - w.shift : o; }
BrickHeader walk_header(BrickWalk w) {
  if (has_velocity() && !brick_inside(w.inner.cell)) return empty_brick_header();
  return brick_at(w.inner.cell);
}

void walk_advance(inout BrickWalk w, vec3 o, vec3 d) {
  if (!has_velocity() || dda_piece_end(w.inner) < w.outer_end) {
    dda_advance(w.inner);
    return;
  }
  dda_advance(w.outer);
  if (velocity_cell_inside(w.outer.cell)) walk_enter_cell(w, o, d);
}

#endif
