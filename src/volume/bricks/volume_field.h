// The volume as the renderer needs it, before compression: per 8^3 brick, the
// channels (sigma_t, k_e.r, k_e.g, k_e.b) of every voxel, or one constant value.
// Built from OpenVDB grids (vdb_loader) or procedurally (tests). A VDB's field
// is not held brick by brick (16 B a voxel, four times the grids): it hands out
// one slab of bricks (one brick coordinate z) at a time, mapped from the grids
// as the brick build asks for it; the grids' voxels are read from the file on
// demand and, for one build, dropped once their slab is made, so loading holds
// the grids' topology, about a layer of their voxels, three slabs and the
// finished bricks (vdb_loader.h, FieldReads).
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace ember {

struct SourceBrick {
  bool constant = false;
  glm::vec4 value{0.0f};            // constant bricks
  std::vector<glm::vec4> voxels;    // 512 values, x fastest (index x + 8y + 64z)
};

// Orders brick coordinates for std::map.
struct IVec3Less {
  bool operator()(const glm::ivec3& a, const glm::ivec3& b) const {
    if (a.z != b.z) return a.z < b.z;
    if (a.y != b.y) return a.y < b.y;
    return a.x < b.x;
  }
};

// The non-zero source bricks of one slab, in (y, x) order.
using BrickSlab = std::vector<std::pair<glm::ivec3, SourceBrick>>;

struct VolumeField {
  // Bricks not listed are zero. Key: brick coordinate = floor(VDB index / 8).
  // Held by in-memory fields (tests, procedural); empty when `produceSlab` is set.
  std::map<glm::ivec3, SourceBrick, IVec3Less> bricks;
  // A streamed field (the VDB loader): fills the slab of brick coordinate z,
  // which lies within [brickMin, brickMax]. Safe to call from several threads at
  // once (a field read once serialises them and refuses a slab asked again).
  std::function<void(int z, BrickSlab& out)> produceSlab;
  glm::ivec3 brickMin{0}, brickMax{-1};  // bricks that may be non-zero (inclusive; empty when max < min)
  // VDB index space (voxel centres at integers) to scene world, in double: index
  // coordinates of 4e7 (a volume far from the VDB origin) lose whole voxels in float.
  glm::dmat4 worldFromIndex{1.0};
  // Source facts for `ember info`.
  glm::ivec3 voxelMin{0}, voxelMax{-1};  // active voxel bounding box, inclusive
  std::vector<std::string> gridNames;    // every grid in the file
  std::string densityGrid, emissionGrid;  // the grids used, as the file names them ("" : none)
  float temperatureMax = 0.0f;           // blackbody emission: the temperature grid's largest value (before mapping)
  // A law applied after interpolation (Cycles'): the lattice refinement (1: none) and the
  // estimated relative error of baking the law per voxel at the VDB's resolution and after
  // refining (-1: not estimated; docs/design.md, "Conventions").
  int temperatureRefine = 1;
  double mappingError = -1.0, refinedMappingError = -1.0;
  uint64_t fileBytes = 0;
  // At most this many bricks store a block (the grids' leaves and tiles, dilated
  // by one brick: a block reads its neighbours); 0: unknown. Lets a build be
  // refused before it starts when its pool cannot fit memory or disk.
  uint64_t storedBrickBound = 0;

  bool empty() const { return brickMax.x < brickMin.x; }
  // Slab z's non-zero bricks, from whichever form the field has.
  void slab(int z, BrickSlab& out) const;
  // Source brick b (tests; a streamed field produces b's whole slab); nullopt: zero.
  std::optional<SourceBrick> brick(glm::ivec3 b) const;
  // Sets brickMin/brickMax from `bricks` (in-memory fields).
  void updateBrickRange();
};

// A field over voxels [0, dims) from a function of the voxel index (tests, mkvol).
VolumeField makeVolumeField(glm::ivec3 dims, const std::function<glm::vec4(glm::ivec3)>& value,
                            const glm::mat4& worldFromIndex = glm::mat4(1.0f));

}  // namespace ember
