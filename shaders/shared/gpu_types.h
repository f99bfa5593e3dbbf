// Structs shared by host and shaders (scalar block layout). Each vec3 is
// followed by a 4-byte scalar; layouts are pinned by tests/unit/gpu_types_test.cpp.
#ifndef EMBER_GPU_TYPES_H
#define EMBER_GPU_TYPES_H
#include "shared/bindings.h"
#include "shared/language.h"

EMBER_BEGIN_NAMESPACE

struct CameraParams {
  vec3 position;            // world space
  float tan_half_fov;       // perspective: tan(vertical fov / 2)
  vec3 forward;             // unit
  float aspect;             // width / height
  vec3 right;               // unit
  float ortho_half_height;  // orthographic: half the view height, world units
  vec3 up;                  // unit
  uint projection;          // EMBER_PROJECTION_*
};

struct BrickGridInfo {
  mat4 index_from_world;    // world -> local index space (voxel centres at integers, brick (0,0,0) at 0)
  mat4 world_from_index;    // its inverse
  uvec3 brick_dims;         // brick table size, with one empty brick of margin on every side
  uint brick_count;
  vec3 bounds_min;          // local index space box covered by the brick table
  uint words_per_voxel;     // voxel pool words per voxel (all channels): float 4, u16 2, u8 1
  vec3 bounds_max;
  float voxel_world_length; // world length of one index unit along the shortest axis
};

// The environment light seen by rays that leave the volume: a constant radiance
// or a lat-long map (environment_light.h documents the mapping), importance
// sampled by texel power.
struct EnvironmentInfo {
  mat4 env_from_world;      // rotation only: world direction -> map frame (y up, -z at the map's centre)
  vec3 scale;               // constant: the radiance; map: multiplies every texel
  uint present;             // 0: no environment light
  uvec2 size;               // map texels (width, height); (0, 0): constant radiance
  uint alias_count;         // slots of the texel alias table (texels with weight > 0)
  uint pad;
};

// One lat-long texel: radiance and the density over solid angle with which
// environment_sample draws a direction in it (realised alias probability / solid angle).
struct EnvironmentTexel {
  vec3 radiance;
  float pdf;                // 1/sr
};

// Transform blur (scene/motion.h): the volume's rigid motion over the shutter as
// keys, interpolated per path time (lib/motion.glsl). The brick grid is built
// at the shutter's open (BrickGridInfo's transforms); these map a path's world
// at its time into the same local index space.
struct MotionKey {
  vec3 translate;           // world
  float time;               // frames
  vec3 rotate;              // radians about x, then y, then z
  float pad;
};

struct MotionInfo {
  mat4 index_from_object;   // local index space from the volume's frame before its rigid motion
  mat4 object_from_index;   // its inverse
  vec2 shutter;             // [open, close], frames
  uint key_count;           // keys in use (>= 2 when EMBER_EFFECT_MOTION is on)
  uint pad;
  MotionKey keys[EMBER_MOTION_MAX_KEYS];
};

// Velocity (Eulerian) blur (volume/motion/velocity_cells.h, lib/velocity.glsl): the
// field at path time t is the static one advected back, f_t(x) = f(x - v t),
// with v constant over each velocity cell, one brick of the grid's lattice
// (brick coordinates c, region [8c - 0.5, 8c + 7.5]). The cells cover the
// brick table grown by the motion radius on every side; their bounds (and
// emission sampling p_V) are the static bricks' max-filtered over each cell's
// sweep (its region shifted by -v t over the shutter), so they hold at every
// time. Walks read the bounds of the path's slice of the shutter (a quarter of
// it: a quarter of the sweep), the whole sweep's only where none applies.
#define EMBER_VELOCITY_TIME_SLICES 4
struct VelocityCell {
  vec3 velocity;            // local index units per frame
  float emission_pdf;       // p_V in this cell's region, per world volume, at any time (0: never sampled)
  float sigma_t_majorant;   // bounds the blurred sigma_t in the region at any time in the shutter
  float emission_bound;     // bounds the blurred k_e there
  uvec2 active_box;         // as BrickHeader's: the whole region, with the sweep's EMBER_BRICK_VACUUM_EMISSION flags
  vec4 slice_majorant;      // sigma_t_majorant over slice k of the shutter (k = 0..3, open to close)
  vec4 slice_emission_bound;
};

struct VelocityInfo {
  uint64_t cells;           // device address of VelocityCell[cell_dims], x fastest
  ivec3 cell_min;           // brick coordinate of cell 0 (<= 0: the margin below the table)
  uint pad0;
  uvec3 cell_dims;
  uint pad1;
};

struct FrameConstants {
  CameraParams camera;
  BrickGridInfo grid;
  uvec2 film_size;          // the camera's whole image, pixels (the film may be a rectangle of it)
  uint seed;
  uint max_steps;           // tentative collisions per tracking walk before it is cut (counted in EMBER_COUNTER_CUT_SEGMENTS)
  vec3 albedo;              // sigma_s / sigma_t per channel
  float phase_g;            // Henyey-Greenstein asymmetry, (-1, 1)
  uint max_depth;           // scattering events per path
  uint rr_depth;            // Russian roulette from this depth on
  uint emission_brick_count; // slots of the emission alias table (0: the scene emits nothing)
  float brick_world_volume; // world volume of one brick's region (8^3 index units)
  EnvironmentInfo environment;
  float emission_max;       // largest k_e of any channel in the grid: bounds what the rest of a ray can add
  uint pixel_jitter;        // 1: primary rays jittered over the pixel (box filter); 0: through pixel centres
  uint effects;             // EMBER_EFFECT_* bits of this frame (frameEffects(); shaders read them through has_*())
  uvec2 film_origin;        // the film: this rectangle of the image (a crop, or all of it)
  uvec2 film_extent;
  uint voxel_page_shift;    // a voxel page holds 1 << voxel_page_shift blocks (render/voxel_pages.h)
  MotionInfo motion;        // used where EMBER_EFFECT_MOTION or EMBER_EFFECT_VELOCITY is on (shutter)
  VelocityInfo velocity;    // used where EMBER_EFFECT_VELOCITY is on
  uint path_sampler;        // EMBER_SAMPLER_*: where a path's pairs come from (shared/path_sequence.h)
  uint residual_points;     // EMBER_RESIDUAL_POINTS_* (never AUTO): segments whose residual is integrated by point pairs
  uint replicates;          // 1 or EMBER_REPLICATES: sample i is point i / replicates of replicate i % replicates
  uint pad_end2;
};

// Push constants of every pass: which part of the film and which samples a
// wave holds. A wave covers film pixels [first_pixel, first_pixel + range_pixels)
// (row-major over the film rectangle) with path_count / range_pixels samples
// each: slot s is film pixel first_pixel + s % range_pixels, sample
// sample_index + s / range_pixels. The random sequence of a sample depends on
// its image pixel and sample index only, so the image does not depend on how
// the film is cut into waves. With a pixel list (adaptive sampling: only some
// pixels get these samples) the wave's pixels are pixel_list[first_pixel + j]
// instead of first_pixel + j, all in the bound film chunk.
struct PushConstants {
  uint sample_index;        // first sample index of the wave
  uint path_count;          // path slots of the wave
  uint compacted;           // 1: per-path passes run over path_list (indirect dispatch), 0: over every path slot
  uint first_pixel;         // film pixel of slot 0
  uint range_pixels;        // film pixels of the wave
  uint film_base;           // film pixel at index 0 of the bound film chunk (EMBER_BINDING_FILM)
  uint64_t pixel_list;      // device address of uint[] film pixels (0: none, the wave's pixels are consecutive)
};

// One slot of an alias table: of the emission sampling distribution p_V over
// bricks (uniform inside a brick's region), or of the environment map's texels.
// With two 32-bit uniforms (a, b) the slot is floor(a * count / 2^32) and the
// draw is `own` when b < threshold, else `alias`: every probability is a ratio
// of integers, so the host computes the one the sampler realises exactly, and
// BrickHeader.emission_pdf / EnvironmentTexel.pdf hold that one
// (src/sampling/alias_table.h).
struct AliasSlot {
  uint own;                 // the slot's own entry (brick table index, texel index)
  uint alias;               // taken when b >= threshold (== own: the slot is all its own)
  uint threshold;
};

// What the EMBER_BINDING_BRICK_HEADERS buffer holds: device addresses of the
// brick table's two levels (volume/bricks/brick_table.h). The headers, like the voxel
// pool and the emission alias table, lie in pages (render/voxel_pages.h), so no
// table is bounded by one allocation (lavapipe: 2 GiB) or one binding (128 MiB).
struct BrickTableAddresses {
  uint64_t headers;         // BrickHeader[] (node 0's empty headers, then 64 per stored node): its first page
  uint64_t nodes;           // uint per node of 4^3 bricks (x fastest): its first header
  uint64_t header_pages;    // uint64 address per page of the headers (read with EMBER_EFFECT_PAGED_TABLES)
  uint64_t emission;        // the emission alias table's first page (all of it without EMBER_EFFECT_PAGED_TABLES)
  uint header_page_shift;   // a header page holds 1 << header_page_shift headers
  uint emission_page_shift; // an EMBER_BINDING_EMISSION page holds 1 << emission_page_shift alias slots
};

// Per brick-table cell. Voxel value = value_min + q * value_step (float storage:
// the raw bits, min 0 and step 1 unused). A brick without voxels holds value_min.
struct BrickHeader {
  uint voxel_block;         // index of its block in the voxel pool (render/voxel_pages.h), or EMBER_BRICK_NO_VOXELS
  float sigma_t_majorant;   // bounds sigma_t over every filtered value in the brick's region, 1/world unit
  float emission_bound;     // bounds every channel of k_e there; 0 lets the line integral skip the brick
  float emission_pdf;       // p_V in this brick's region, per world volume (0: never sampled)
  vec4 value_min;           // per channel (sigma_t, k_e.rgb)
  vec4 value_step;
  // Where filtered sigma_t can be non-zero inside the brick's region, for the
  // nearest (x) and trilinear (y) filter: a box in half-voxel units from the
  // region's low corner 8b - 0.5, 5 bits per bound (lo.x, lo.y, lo.z, hi.x,
  // hi.y, hi.z). Tracking skips the rest of the region, so a dense face does not
  // cost its majorant across the empty brick beside it. Bit 30: EMBER_BRICK_VACUUM_EMISSION.
  uvec2 active_box;
};

// Packs an active box given in half-voxel units [0, 16] per bound; lo > hi on an axis: empty.
EMBER_INLINE uint brick_active_box_pack(uvec3 lo, uvec3 hi) {
  return lo.x | (lo.y << 5u) | (lo.z << 10u) | (hi.x << 15u) | (hi.y << 20u) | (hi.z << 25u);
}

// One path (camera sample) in flight.
struct PathState {
  vec3 origin;              // world space
  uint pixel;
  vec3 direction;           // world space, unit
  uint sample_index;
  vec3 radiance;            // contribution collected so far
  uint rng_dimension;       // the next draw of the path's hashed stream (shared/rng.h)
  vec3 throughput;
  uint steps;               // voxel + tracking steps taken (benchmark counter)
  uint depth;               // scattering events so far
  uint alive;               // 1 while the path goes on; 0 once it left the volume or was terminated
  float emission_weight;    // MIS weight of the emission collected on the next segment (1 for camera rays)
  float environment_weight; // MIS weight of the environment seen if the next segment escapes
  float time;               // in the shutter, frames: every lookup of the path sees the volume at this time
};

// Head of the compacted list of live paths (followed by their indices). The
// first three words are the indirect dispatch of the passes that read it.
struct PathListHeader {
  uvec3 groups;             // workgroups to cover `count` paths
  uint count;               // live paths listed
};

// Running sums per pixel, in double so 1e6+ samples accumulate without drift.
// The sums are double-double (render/film_sums.h): each add keeps its rounding
// error (TwoSum) in the _lo part, so sum + sum_lo is the samples' sum to about
// 2^-100 whatever the order of adds, and films of sample ranges rendered apart
// merge into the same image as one render (ember merge).
struct FilmPixel {
  double sum[3];
  double sum_sq[3];
  double steps;
  double samples;
  double sum_lo[3];
  double sum_sq_lo[3];
  // Replicate 0's samples (even sample indices, shared/path_sequence.h): the
  // sum of their Rec. 709 luminance (double-double) and their count. With the
  // totals above they give both replicates' means (analysis/replicate_error.h).
  double replicate0_sum;
  double replicate0_sum_lo;
  double replicate0_samples;
};

EMBER_END_NAMESPACE
#endif
