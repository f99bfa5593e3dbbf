// Velocity (Eulerian) blur's data (docs/design.md "Velocity blur"; shaders:
// lib/velocity.glsl). At path time t the field is the static one advected back,
// f_t(x) = f(x - v(x) t) (the semi-Lagrangian step of Cycles and MoonRay), with
// v constant over each velocity cell: one brick of the grid's lattice, holding
// the mean of the velocity at its eight octant centres. Constant per cell, the
// blurred field along a ray is the static field along shifted ray pieces, so
// the exact integrator, the line integrals and tracking stay exact on it, and
// the static bricks' majorants and bounds bound it; what a trilinear velocity
// would give instead is a field no ray piece integrates in closed form.
//
// The cells cover the brick table grown on every side by the motion radius
// max |v| * max |t| (in bricks, rounded up), so the blurred field has cells
// where the static one has none, and emission sampling p_V runs over the cells
// with each cell's weight the largest static p_V within its swept region (the
// cell's region shifted by -v t over the shutter): every cell where the blurred
// k_e can be non-zero at some time can be drawn.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "shared/gpu_types.h"
#include "volume/bricks/brick_grid.h"

namespace ember {

// Velocity at a local index position of the grid (voxel centres at integers),
// in local index units per frame; 0 where the source has none.
using VelocitySampler = std::function<glm::dvec3(glm::dvec3 local)>;

struct VelocityCellOptions {
  glm::vec2 shutter{0.0f};     // [open, close], frames: times paths draw (the VDB is frame time 0)
  double maxSpeed = 0.0;       // > 0: cell speeds above it (local index units per frame) are clamped to it
  // Negative-control tests only: false leaves p_V on the static bricks
  // (undilated), or the cells on the table alone (no margin).
  bool dilateEmission = true;
  bool growMargin = true;
};

struct VelocityCells {
  glm::ivec3 cellMin{0};                 // brick coordinate of cell 0 (-margin)
  glm::uvec3 dims{0};                    // cells per axis: the table's bricks plus 2 * margin
  int marginBricks = 0;                  // cells beyond the table on every side
  std::vector<gpu::VelocityCell> cells;  // x fastest
  std::vector<gpu::AliasSlot> emission;  // p_V over the cells (dense cell index); empty: nothing emits
  double maxSpeed = 0.0;                 // largest cell speed after the clamp, local index units per frame
  double rawMaxSpeed = 0.0;              // before the clamp
  uint64_t clampedCells = 0;             // cells whose speed was clamped (max_speed, or the margin's bound)
  double radius = 0.0;                   // motion radius max |v| * max |t|, local index units
  uint64_t emittingCells = 0;            // cells with p_V > 0
  // The largest tear between neighbouring cells over the shutter, |v_a - v_b| max |t|
  // (local index units), over pairs where either static brick holds density or emission.
  double maxSeam = 0.0;

  // Whether any lookup moves: some cell has a velocity and the shutter leaves time 0.
  bool moves() const { return radius > 0.0; }
  uint64_t bytes() const { return cells.size() * sizeof(gpu::VelocityCell) + emission.size() * sizeof(gpu::AliasSlot); }
  uint64_t contentHash() const;  // XXH3-64 of the cells and the emission table: part of the render identity
  // The box of local index space the cells cover (FrameConstants.grid.bounds with velocity blur).
  glm::vec3 boundsMin() const { return glm::vec3(cellMin * 8) - 0.5f; }
  glm::vec3 boundsMax() const { return glm::vec3((cellMin + glm::ivec3(dims)) * 8) - 0.5f; }
};

// Cells of `grid`'s lattice from `velocity`. The table's cells are sampled first
// and their largest speed (after options.maxSpeed) bounds the margin's, so the
// margin that radius asks for is wide enough for every cell in it.
VelocityCells buildVelocityCells(const BrickGrid& grid, const VelocitySampler& velocity, const VelocityCellOptions& options);

}  // namespace ember
