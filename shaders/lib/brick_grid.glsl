// Brick grid lookups and the lattice DDA used at both brick and voxel level.
// Local index space: voxel v has its centre at integer v; brick b holds voxels
// [8b, 8b+7] and owns the continuous region [8b-0.5, 8b+7.5] per axis.
#ifndef EMBER_BRICK_GRID_GLSL
#define EMBER_BRICK_GRID_GLSL
#include "lib/resources.glsl"
#include "lib/motion.glsl"

const float EMBER_FAR = 3.0e38;

bool brick_inside(ivec3 b) {
  return all(greaterThanEqual(b, ivec3(0))) && all(lessThan(b, ivec3(frame.grid.brick_dims)));
}

// Lookups read one brick: its block holds its voxels and a one-voxel apron
// (shared/brick_layout.h), and a brick without a block (constant, e.g. empty)
// holds its value in value_min. The block is read either way and the value
// selected, without a branch: lanes of lavapipe's SIMD rows in stored and
// constant bricks would otherwise run both sides. Offset 0 is a valid block
// (the pool always holds one).

// Device address of brick header h's block (block 0 for a brick without one):
// page voxel_block >> voxel_page_shift, then the block's place in that page.
uint64_t brick_block_address(BrickHeader h) {
  uint block = h.voxel_block != EMBER_BRICK_NO_VOXELS ? h.voxel_block : 0u;
  uint within = block & ((1u << frame.voxel_page_shift) - 1u);
  return voxel_pages[block >> frame.voxel_page_shift] + uint64_t(within * (brick_block_words(SPEC_STORAGE) * 4u));
}

// sigma_t of block voxel i (brick_apron_index) of brick header h, decoded.
float brick_sigma_t(BrickHeader h, uint i) {
  bool stored = h.voxel_block != EMBER_BRICK_NO_VOXELS;
  uint word = VoxelWords(brick_block_address(h)).w[brick_voxel_word(SPEC_STORAGE, i, 0u)];
  if (SPEC_STORAGE == EMBER_STORAGE_FLOAT) return stored ? uintBitsToFloat(word) : h.value_min.x;
  uint q = (word >> brick_voxel_shift(SPEC_STORAGE, 0u)) & brick_quant_mask(SPEC_STORAGE);
  return stored ? quant_decode(h.value_min.x, h.value_step.x, q) : h.value_min.x;
}

// All channels (sigma_t, k_e.rgb) of block voxel i of brick header h, decoded.
vec4 brick_voxel_all(BrickHeader h, uint i) {
  bool stored = h.voxel_block != EMBER_BRICK_NO_VOXELS;
  uint64_t block = brick_block_address(h);
  if (SPEC_STORAGE == EMBER_STORAGE_FLOAT) {
    vec4 v = uintBitsToFloat(VoxelWords4(block).w[i]);
    return stored ? v : h.value_min;
  }
  uvec4 q;
  if (SPEC_STORAGE == EMBER_STORAGE_U16) {
    uvec2 w = VoxelWords2(block).w[i];
    q = uvec4(w.x & 0xFFFFu, w.x >> 16u, w.y & 0xFFFFu, w.y >> 16u);
  } else {
    uint w = VoxelWords(block).w[i];
    q = uvec4(w & 0xFFu, (w >> 8u) & 0xFFu, (w >> 16u) & 0xFFu, w >> 24u);
  }
  return stored ? h.value_min + vec4(q) * h.value_step : h.value_min;
}

// The brick whose region [8b-0.5, 8b+7.5] holds local index-space position p
// (for nearest filtering also the brick that owns voxel round(p)).
ivec3 region_brick(vec3 p) { return ivec3(floor(p + 0.5)) >> 3; }

// Block position of voxel v read through brick b (v - 8b + 1, in [0, 9] for
// voxels of b's region's lookups).
ivec3 apron_position(ivec3 b, ivec3 v) { return v - EMBER_BRICK_SIZE * b + 1; }

// sigma_t of one voxel (1/world unit), through the brick that owns it; 0 outside the table.
float voxel_sigma_t(ivec3 v) {
  ivec3 b = v >> 3;
  if (!brick_inside(b)) return 0.0;
  return brick_sigma_t(brick_at(b), brick_apron_index(apron_position(b, v)));
}

// Block index of the low corner of the trilinear cell at p in its region's brick b,
// and the offsets of the other seven corners.
const uint EMBER_CORNER_OFFSET[8] = uint[8](0u, 1u, 10u, 11u, 100u, 101u, 110u, 111u);

// Filtered sigma_t at local index-space position p read through brick b's
// block (header h): p lies in b's region [8b-0.5, 8b+7.5] (a DDA's current
// brick), so no table lookup. The block holds every voxel the filter reads
// there; positions a rounding outside still read inside the block (the corner
// is clamped to it), and the value is the one b's majorant bounds.
float brick_grid_sigma_t(BrickHeader h, ivec3 b, vec3 p) {
  ivec3 lo = EMBER_BRICK_SIZE * b - 1;
  if (SPEC_FILTER == EMBER_FILTER_NEAREST) {
    ivec3 v = clamp(ivec3(floor(p + 0.5)), lo, lo + EMBER_BRICK_SIZE + 1);
    return brick_sigma_t(h, brick_apron_index(apron_position(b, v)));
  }
  vec3 c = floor(p);
  vec3 f = p - c;
  uint base = brick_apron_index(apron_position(b, clamp(ivec3(c), lo, lo + EMBER_BRICK_SIZE)));
  float s = 0.0;
  for (uint k = 0u; k < 8u; ++k) s += trilinear_weight(f, k) * brick_sigma_t(h, base + EMBER_CORNER_OFFSET[k]);
  return s;
}

// Filtered (sigma_t, k_e.rgb) at p read through brick b's block (header h), as
// brick_grid_sigma_t reads sigma_t: the same voxels tracking reads there.
vec4 brick_grid_all(BrickHeader h, ivec3 b, vec3 p) {
  ivec3 lo = EMBER_BRICK_SIZE * b - 1;
  if (SPEC_FILTER == EMBER_FILTER_NEAREST) {
    ivec3 v = clamp(ivec3(floor(p + 0.5)), lo, lo + EMBER_BRICK_SIZE + 1);
    return brick_voxel_all(h, brick_apron_index(apron_position(b, v)));
  }
  vec3 c = floor(p);
  vec3 f = p - c;
  uint base = brick_apron_index(apron_position(b, clamp(ivec3(c), lo, lo + EMBER_BRICK_SIZE)));
  vec4 s = vec4(0.0);
  for (uint k = 0u; k < 8u; ++k) s += trilinear_weight(f, k) * brick_voxel_all(h, base + EMBER_CORNER_OFFSET[k]);
  return s;
}

// Filtered sigma_t at local index-space position p.
float grid_sigma_t(vec3 p) {
  if (SPEC_FILTER == EMBER_FILTER_NEAREST) return voxel_sigma_t(ivec3(floor(p + 0.5)));
  ivec3 b = region_brick(p);
  if (!brick_inside(b)) return 0.0;
  return brick_grid_sigma_t(brick_at(b), b, p);
}

// Filtered (sigma_t, k_e.rgb) at local index-space position p, through the
// brick whose region holds it (for nearest also the brick that owns voxel round(p)).
vec4 grid_all(vec3 p) {
  ivec3 b = region_brick(p);
  if (!brick_inside(b)) return vec4(0.0);
  return brick_grid_all(brick_at(b), b, p);
}

// Amanatides-Woo traversal of a lattice of cells of size `cell_size`, shifted so
// that cell c spans [c*cell_size - offset, (c+1)*cell_size - offset] per axis.
// The ray is p(t) = o + t*d in local index space, t in world units.
struct Dda {
  ivec3 cell;
  ivec3 step_dir;
  vec3 t_next;   // t at which the ray crosses the next boundary, per axis
  vec3 t_delta;  // t between boundaries, per axis
  float t;       // start of the current cell piece
};

Dda dda_begin(vec3 o, vec3 d, float cell_size, float offset, float t_start, ivec3 cell_lo, ivec3 cell_hi) {
  Dda s;
  vec3 q = (o + t_start * d + offset) / cell_size;
  s.cell = clamp(ivec3(floor(q)), cell_lo, cell_hi);
  s.t = t_start;
  for (int a = 0; a < 3; ++a) {
    float da = d[a] / cell_size;
    if (da > 0.0) {
      s.step_dir[a] = 1;
      s.t_delta[a] = 1.0 / da;
      s.t_next[a] = t_start + max(float(s.cell[a] + 1) - q[a], 0.0) / da;
    } else if (da < 0.0) {
      s.step_dir[a] = -1;
      s.t_delta[a] = -1.0 / da;
      s.t_next[a] = t_start + min(float(s.cell[a]) - q[a], 0.0) / da;
    } else {
      s.step_dir[a] = 0;
      s.t_delta[a] = EMBER_FAR;
      s.t_next[a] = EMBER_FAR;
    }
  }
  return s;
}

// End of the current cell piece.
float dda_piece_end(Dda s) { return min(s.t_next.x, min(s.t_next.y, s.t_next.z)); }

// Moves to the next cell; the new piece starts where the old one ended.
void dda_advance(inout Dda s) {
  float t_end = dda_piece_end(s);
  int a = (s.t_next.x <= s.t_next.y && s.t_next.x <= s.t_next.z) ? 0 : (s.t_next.y <= s.t_next.z ? 1 : 2);
  s.cell[a] += s.step_dir[a];
  s.t_next[a] += s.t_delta[a];
  s.t = t_end;
}

// The bricks of the table along a ray (walks with velocity blur: lib/velocity.glsl).
Dda brick_dda_begin(vec3 o, vec3 d, float t_start) {
  return dda_begin(o, d, float(EMBER_BRICK_SIZE), 0.5, t_start, ivec3(0), ivec3(frame.grid.brick_dims) - 1);
}

// Ray against the brick table's box (with velocity blur: the velocity cells' box): [t_enter, t_exit] clipped to t >= 0; empty if t_enter >= t_exit.
vec2 grid_clip(vec3 o, vec3 d) { return clip_to_box(o, d, frame.grid.bounds_min, frame.grid.bounds_max, 0.0, EMBER_FAR); }

#endif
