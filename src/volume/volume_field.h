// The volume as the renderer needs it, before compression: per 8^3 brick, the
// channels (sigma_t, k_e.r, k_e.g, k_e.b) of every voxel, or one constant value.
// Built from OpenVDB grids (vdb_loader) or procedurally (tests).
#pragma once
#include <cstdint>
#include <functional>
#include <map>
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

struct VolumeField {
  // Bricks not listed are zero. Key: brick coordinate = floor(VDB index / 8).
  std::map<glm::ivec3, SourceBrick, IVec3Less> bricks;
  // VDB index space (voxel centres at integers) to scene world, in double: index
  // coordinates of 4e7 (a volume far from the VDB origin) lose whole voxels in float.
  glm::dmat4 worldFromIndex{1.0};
  // Source facts for `ember info`.
  glm::ivec3 voxelMin{0}, voxelMax{-1};  // active voxel bounding box, inclusive
  std::vector<std::string> gridNames;    // every grid in the file
  std::string densityGrid, emissionGrid;  // the grids used, as the file names them ("" : none)
  float temperatureMax = 0.0f;           // blackbody emission: the temperature grid's largest value (before mapping)
  uint64_t fileBytes = 0;
};

// A field over voxels [0, dims) from a function of the voxel index (tests, mkvol).
VolumeField makeVolumeField(glm::ivec3 dims, const std::function<glm::vec4(glm::ivec3)>& value,
                            const glm::mat4& worldFromIndex = glm::mat4(1.0f));

}  // namespace ember
