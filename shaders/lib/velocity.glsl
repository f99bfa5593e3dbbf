// Velocity (Eulerian) blur (docs/design.md "Velocity blur"; host side
// volume/motion/velocity_cells.h). At path time t the field is the static one
// advected back along the velocity, f_t(x) = f(x - v(x) t), the semi-Lagrangian
// step production renderers take, with v constant over each velocity cell (one
// brick of the lattice). Inside one cell the blurred field along a ray is the
// static field along the same ray shifted by -v t, so every walk here visits
// velocity cells (BrickWalk) and reads the static field along the shifted ray:
// tracking, line integrals, the residual and exact integrators run unchanged
// on those pieces, with the cells' bounds, and stay exact (their closed forms
// and Gauss rules hold per lattice cell). Without EMBER_EFFECT_VELOCITY a walk
// is the plain brick DDA (the same instructions as before this file).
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

// A brick outside the table: empty.
BrickHeader empty_brick_header() {
  return BrickHeader(EMBER_BRICK_NO_VOXELS, 0.0, 0.0, 0.0, vec4(0.0), vec4(0.0), uvec2(0u));
}

// The pieces of a ray that walks visit, each with a header whose bounds hold
// on it (majorant, emission bound, vacuum flags: what tracking, line integrals
// and the exact integrator skip and weight by) and the origin its lookups read
// the static field along. Without velocity: the static bricks (brick DDA).
// With velocity: the velocity cells, each with its bounds max-filtered over
// the cell's sweep (VelocityCell), lookups along the ray shifted by the cell's
// -v t, and lattice cells fetched through whichever static brick holds them.
struct BrickWalk {
  Dda dda;     // static bricks, or velocity cells
  vec3 shift;  // the current velocity cell's shift (0 without velocity)
};

// A DDA along a shifted ray may start outside the table: its cells are not clamped to it.
const int EMBER_WALK_UNBOUNDED = 1 << 24;

void walk_enter_cell(inout BrickWalk w) { w.shift = velocity_shift(w.dda.cell); }

BrickWalk walk_begin(vec3 o, vec3 d, float t_start) {
  BrickWalk w;
  w.shift = vec3(0.0);
  if (!has_velocity()) {
    w.dda = brick_dda_begin(o, d, t_start);
    return w;
  }
  w.dda = dda_begin(o, d, float(EMBER_BRICK_SIZE), 0.5, t_start, frame.velocity.cell_min,
                    frame.velocity.cell_min + ivec3(frame.velocity.cell_dims) - 1);
  walk_enter_cell(w);
  return w;
}

// Whether the walk has a piece starting before t_end.
bool walk_going(BrickWalk w, float t_end) {
  return (has_velocity() ? velocity_cell_inside(w.dda.cell) : brick_inside(w.dda.cell)) && w.dda.t < t_end;
}

ivec3 walk_cell(BrickWalk w) { return w.dda.cell; }
float walk_start(BrickWalk w) { return w.dda.t; }
float walk_end(BrickWalk w) { return dda_piece_end(w.dda); }
// Origin of the ray whose static field the current piece's lookups read.
vec3 walk_origin(BrickWalk w, vec3 o) { return has_velocity() ? o - w.shift : o; }

// The path's slice of the shutter (VelocityCell::slice_majorant): its bounds
// hold for every time in it, a quarter of the sweep's dilation.
int velocity_time_slice() {
  vec2 shutter = frame.motion.shutter;
  float u = shutter.y > shutter.x ? (velocity_path_time - shutter.x) / (shutter.y - shutter.x) : 0.0;
  return clamp(int(u * float(EMBER_VELOCITY_TIME_SLICES)), 0, EMBER_VELOCITY_TIME_SLICES - 1);
}

// The bounds of the current piece: the static brick's header, or the velocity
// cell's bounds at the path's time slice as a header without voxels (only
// its bounds are read).
BrickHeader walk_header(BrickWalk w) {
  if (!has_velocity()) return brick_at(w.dda.cell);
  VelocityCell c = velocity_cell(w.dda.cell);
  int k = velocity_time_slice();
  return BrickHeader(EMBER_BRICK_NO_VOXELS, c.slice_majorant[k], c.slice_emission_bound[k], c.emission_pdf, vec4(0.0),
                     vec4(0.0), c.active_box);
}

void walk_advance(inout BrickWalk w) {
  dda_advance(w.dda);
  if (has_velocity() && velocity_cell_inside(w.dda.cell)) walk_enter_cell(w);
}

// Filtered sigma_t at the shifted position p (walk_origin's ray) of the current piece.
float walk_sigma_t(BrickWalk w, BrickHeader h, vec3 p) {
  if (has_velocity()) return grid_sigma_t(p);
  return brick_grid_sigma_t(h, w.dda.cell, p);
}

// Filtered (sigma_t, k_e.rgb) at the shifted position p of the current piece.
vec4 walk_all(BrickWalk w, BrickHeader h, vec3 p) {
  if (has_velocity()) return grid_all(p);
  return brick_grid_all(h, w.dda.cell, p);
}

#endif
