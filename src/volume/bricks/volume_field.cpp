#include "volume/bricks/volume_field.h"

namespace ember {

void VolumeField::slab(int z, BrickSlab& out) const {
  out.clear();
  if (empty() || z < brickMin.z || z > brickMax.z) return;
  if (produceSlab) {
    produceSlab(z, out);
    return;
  }
  for (auto it = bricks.lower_bound(glm::ivec3(brickMin.x, brickMin.y, z)); it != bricks.end() && it->first.z == z; ++it)
    out.emplace_back(it->first, it->second);
}

std::optional<SourceBrick> VolumeField::brick(glm::ivec3 b) const {
  if (!produceSlab) {
    auto it = bricks.find(b);
    if (it == bricks.end()) return std::nullopt;
    return it->second;
  }
  BrickSlab s;
  slab(b.z, s);
  for (auto& [c, src] : s)
    if (c == b) return src;
  return std::nullopt;
}

void VolumeField::updateBrickRange() {
  brickMin = glm::ivec3(0);
  brickMax = glm::ivec3(-1);
  if (bricks.empty()) return;
  brickMin = brickMax = bricks.begin()->first;
  for (auto& [c, b] : bricks) {
    brickMin = glm::min(brickMin, c);
    brickMax = glm::max(brickMax, c);
  }
}

VolumeField makeVolumeField(glm::ivec3 dims, const std::function<glm::vec4(glm::ivec3)>& value,
                            const glm::mat4& worldFromIndex) {
  VolumeField f;
  f.worldFromIndex = glm::dmat4(worldFromIndex);
  f.voxelMin = glm::ivec3(0);
  f.voxelMax = dims - 1;
  glm::ivec3 nb = (dims + 7) / 8;
  for (int bz = 0; bz < nb.z; ++bz)
    for (int by = 0; by < nb.y; ++by)
      for (int bx = 0; bx < nb.x; ++bx) {
        SourceBrick b;
        b.voxels.resize(512);
        bool any = false;
        for (int z = 0; z < 8; ++z)
          for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
              glm::ivec3 v(bx * 8 + x, by * 8 + y, bz * 8 + z);
              glm::vec4 s(0.0f);
              if (v.x < dims.x && v.y < dims.y && v.z < dims.z) s = value(v);
              b.voxels[size_t(x + 8 * (y + 8 * z))] = s;
              any = any || s != glm::vec4(0.0f);
            }
        if (any) f.bricks.emplace(glm::ivec3(bx, by, bz), std::move(b));
      }
  f.updateBrickRange();
  return f;
}

}  // namespace ember
