// Sparse brick grid: the VolumeField compressed for the GPU. One brick per
// 8^3 voxels (one per OpenVDB leaf), stored as a block of 10^3 voxels (its own
// and a one-voxel apron, so a lookup reads one brick); bricks whose block is
// constant need no voxel storage; the brick table (with one empty brick of margin per side;
// sparse, volume/bricks/brick_table.h) maps brick coordinates to headers holding the
// quantisation range and the majorant.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "shared/gpu_types.h"
#include "volume/bricks/block_pool.h"
#include "volume/bricks/brick_table.h"
#include "volume/bricks/volume_field.h"

namespace ember {

struct BrickGridStats {
  uint64_t bricksTotal = 0, bricksWithVoxels = 0, bricksConstant = 0, bricksEmpty = 0;
  std::array<float, 4> maxQuantisationError{};   // per channel (sigma_t, k_e.rgb), absolute
  std::array<float, 4> maxValue{};             // per channel, max |value| (k_e may be negative in a channel)
  uint64_t headerBytes = 0, voxelBytes = 0;     // the sparse table's bytes (nodes and headers), the pool's
  uint64_t denseHeaderBytes = 0;                 // a dense table's
  uint64_t denseFloatBytes = 0;   // density + 3 emission channels as dense float over the active bbox
  uint64_t bricksVacuumEmission[2] = {0, 0};  // per filter (EMBER_FILTER_*): bricks flagged EMBER_BRICK_VACUUM_EMISSION
  uint64_t voxelsEmittingInMedium = 0;         // voxels with sigma_t > 0 and k_e > 0 (decoded)
};

struct BrickGrid {
  gpu::BrickGridInfo info{};                // index_from_world includes the scene transform
  BrickTable table;                         // brick headers
  BlockPool voxels;                         // blocks of bricks with voxels (block 0 always exists)
  glm::ivec3 originVoxel{0};                // VDB index of local index (0,0,0)
  uint32_t storage = 0;
  BrickGridStats stats;
  // Emission sampling p_V: alias table over bricks whose filtered k_e can be
  // non-zero, each weighted by the mean luminance of its voxels plus 5% of its
  // bound (so every brick that can emit has p_V > 0, which unbiased MIS needs);
  // headers hold the probability it realises (sampling/alias_table.h). Slots
  // name bricks by their dense index over the table (x fastest: BrickTable::coord).
  std::vector<gpu::AliasSlot> emission;
  // Whether some brick has EMBER_BRICK_VACUUM_EMISSION for `filter` (EMBER_FILTER_*).
  bool hasVacuumEmission(uint32_t filter) const { return stats.bricksVacuumEmission[filter] > 0; }
  float brickWorldVolume = 0.0f;

  // XXH3-64 of what the device receives (info, the table's nodes and headers, the emission table and
  // poolHash of the blocks): the render identity's volume.content. Computed on
  // each call unless `knownContentHash` holds it (a brick cache verified it on load).
  uint64_t contentHash() const;
  uint64_t contentHashWithPool(uint64_t poolDigest) const;
  std::optional<uint64_t> knownContentHash;

  // Decoded value of one voxel (local index) through the brick that owns it, as
  // the shaders' voxel lookups read it; 0 outside.
  glm::vec4 voxel(glm::ivec3 local) const;
  // The same through brick b's block (b's own voxels and its one-voxel apron):
  // what lookups in b's region read. With quantised storage a voxel of the
  // apron decodes in b's range, so it may differ from voxel() by a quantisation step.
  glm::vec4 voxelThrough(glm::ivec3 b, glm::ivec3 local) const;
};

// XXH3-64 of a pool's blocks in order (the bytes a brick cache file holds, without padding).
uint64_t poolHash(const BlockPool& pool);

// `majorantScale` < 1 deliberately breaks the majorant bound (negative-control tests only).
// `sink` set: the pool is written segment by segment through it and not kept
// (BlockPool's file-backed build; volume/cache/brick_cache.h).
BrickGrid buildBrickGrid(const VolumeField& field, uint32_t storage, float majorantScale = 1.0f,
                         BlockPool::SegmentSink sink = {});

}  // namespace ember
