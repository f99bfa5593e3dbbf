#include "volume/brick_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "shared/bindings.h"
#include "shared/brick_layout.h"
#include "shared/sampling.h"
#include "sampling/alias_table.h"

namespace ember {
namespace {

uint32_t quantLevels(uint32_t storage) { return storage == EMBER_STORAGE_U16 ? 65535u : 255u; }

// Safety factor on majorants: covers float rounding of the decode on the GPU
// (FMA contraction) and of trilinear weights whose sum exceeds 1 by a few ulps.
constexpr float kMajorantRounding = 1.0f + 1e-5f;

// Half-voxel units from a brick's region's low corner 8b - 0.5: voxel u (relative
// to 8b) sits at 2u + 1.
int halfVoxel(int u) { return 2 * u + 1; }

// What one brick's block says about its region [8b-0.5, 8b+7.5], from the
// decoded values the shaders read (own voxels and apron alike):
// - sigma_t_majorant and emission_bound: maxima over the block, which holds
//   every voxel a lookup in the region interpolates (trilinear reads 8b-1 ..
//   8b+8, nearest 8b .. 8b+7), so they bound the filtered field there;
// - active_box[filter]: where filtered sigma_t can be non-zero, within one
//   voxel (trilinear) or half a voxel (nearest) of a voxel with sigma_t > 0;
//   tracking skips the rest, so a dense face does not cost its majorant across
//   the empty brick beside it;
// - EMBER_BRICK_VACUUM_EMISSION: a voxel the filter reads with sigma_t = 0 and
//   k_e > 0 (filtered sigma_t vanishes on a piece only where every voxel it
//   interpolates has sigma_t = 0, so emission there comes from such a voxel).
struct RegionFacts {
  float maxSigma = 0.0f, maxEmission = 0.0f;
  glm::ivec3 lo[2] = {glm::ivec3(INT32_MAX), glm::ivec3(INT32_MAX)}, hi[2] = {glm::ivec3(INT32_MIN), glm::ivec3(INT32_MIN)};
  bool vacuum[2] = {false, false};

  // Voxel u = v - 8b (in [-1, 8]) with decoded `value`.
  void add(glm::ivec3 u, glm::vec4 value) {
    const bool own = glm::all(glm::greaterThanEqual(u, glm::ivec3(0))) && glm::all(glm::lessThan(u, glm::ivec3(8)));
    const bool emits = value.y > 0.0f || value.z > 0.0f || value.w > 0.0f;
    maxSigma = std::max(maxSigma, value.x);
    maxEmission = std::max(maxEmission, gpu::max_component(glm::vec3(value.y, value.z, value.w)));
    for (int filter = 0; filter < 2; ++filter) {
      if (filter == EMBER_FILTER_NEAREST && !own) continue;
      if (value.x == 0.0f && emits) vacuum[filter] = true;
      if (value.x <= 0.0f) continue;
      const int reach = filter == EMBER_FILTER_NEAREST ? 1 : 2;
      const glm::ivec3 c(halfVoxel(u.x), halfVoxel(u.y), halfVoxel(u.z));
      lo[filter] = glm::min(lo[filter], c - reach);
      hi[filter] = glm::max(hi[filter], c + reach);
    }
  }
  // A brick of one value everywhere its lookups read.
  void addConstant(glm::vec4 value) {
    add(glm::ivec3(0), value);
    add(glm::ivec3(7), value);
  }
};

// The block voxels of table brick t from the source bricks: sources[k] is the
// source brick of table brick k, or null (zero).
glm::vec4 sourceVoxel(const std::vector<const SourceBrick*>& sources, glm::ivec3 dims, glm::ivec3 v) {
  const glm::ivec3 t(v.x >> 3, v.y >> 3, v.z >> 3);
  if (glm::any(glm::lessThan(t, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(t, dims))) return glm::vec4(0.0f);
  const SourceBrick* b = sources[size_t(t.x) + size_t(dims.x) * (size_t(t.y) + size_t(dims.y) * size_t(t.z))];
  if (!b) return glm::vec4(0.0f);
  if (b->constant) return b->value;
  return b->voxels[size_t((v.x & 7) + 8 * ((v.y & 7) + 8 * (v.z & 7)))];
}

}  // namespace

glm::vec4 BrickGrid::voxel(glm::ivec3 v) const { return voxelThrough(glm::ivec3(v.x >> 3, v.y >> 3, v.z >> 3), v); }

glm::vec4 BrickGrid::voxelThrough(glm::ivec3 b, glm::ivec3 v) const {
  glm::uvec3 d = info.brick_dims;
  if (b.x < 0 || b.y < 0 || b.z < 0 || uint32_t(b.x) >= d.x || uint32_t(b.y) >= d.y || uint32_t(b.z) >= d.z)
    return glm::vec4(0.0f);
  const gpu::BrickHeader& h = headers[size_t(b.x) + d.x * (size_t(b.y) + d.y * size_t(b.z))];
  if (h.voxel_block == EMBER_BRICK_NO_VOXELS) return h.value_min;
  const glm::ivec3 a = v - 8 * b + 1;
  if (glm::any(glm::lessThan(a, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(a, glm::ivec3(EMBER_BRICK_APRON_SIZE))))
    throw std::logic_error("BrickGrid::voxelThrough: voxel outside the brick's block");
  const uint32_t i = gpu::brick_apron_index(a);
  glm::vec4 out;
  for (uint32_t c = 0; c < 4; ++c) {
    uint32_t word = voxels[size_t(h.voxel_block) * gpu::brick_block_words(storage) + gpu::brick_voxel_word(storage, i, c)];
    if (storage == EMBER_STORAGE_FLOAT) {
      std::memcpy(&out[int(c)], &word, 4);
    } else {
      uint32_t q = (word >> gpu::brick_voxel_shift(storage, c)) & gpu::brick_quant_mask(storage);
      out[int(c)] = gpu::quant_decode(h.value_min[int(c)], h.value_step[int(c)], q);
    }
  }
  return out;
}

BrickGrid buildBrickGrid(const VolumeField& field, uint32_t storage, float majorantScale) {
  BrickGrid g;
  g.storage = storage;
  const uint32_t wordsPerBrick = gpu::brick_block_words(storage);
  g.info.words_per_voxel = gpu::brick_words_per_voxel(storage);

  glm::ivec3 bmin(0), bmax(-1);
  if (!field.bricks.empty()) {
    bmin = bmax = field.bricks.begin()->first;
    for (auto& [c, b] : field.bricks) {
      bmin = glm::min(bmin, c);
      bmax = glm::max(bmax, c);
    }
  }
  // One empty brick of margin per side: trilinear filtering reaches half a voxel
  // beyond the outermost voxels, and the DDA needs nothing outside the table.
  glm::ivec3 tableMin = bmin - 1;
  glm::ivec3 dims = bmax - bmin + 3;
  uint64_t count = uint64_t(dims.x) * uint64_t(dims.y) * uint64_t(dims.z);
  if (count > (uint64_t(1) << 27)) throw std::runtime_error("brick table too large");
  g.info.brick_dims = glm::uvec3(dims);
  g.info.brick_count = uint32_t(count);
  g.originVoxel = tableMin * 8;
  g.info.bounds_min = glm::vec3(-0.5f);
  g.info.bounds_max = glm::vec3(dims * 8) - 0.5f;
  // Composed in double, then rounded once: the local index space starts at the
  // table's corner, so its coordinates stay small however far the VDB index
  // space puts the volume (float composition shifted it by a brick at 4e7).
  glm::dmat4 localFromIndex(1.0);
  localFromIndex[3] = glm::dvec4(-glm::dvec3(g.originVoxel), 1.0);
  const glm::dmat4 indexFromWorld = localFromIndex * glm::inverse(field.worldFromIndex);
  g.info.index_from_world = glm::mat4(indexFromWorld);
  g.info.world_from_index = glm::mat4(glm::inverse(indexFromWorld));
  glm::dvec3 axisLen(glm::length(glm::dvec3(field.worldFromIndex[0])), glm::length(glm::dvec3(field.worldFromIndex[1])),
                     glm::length(glm::dvec3(field.worldFromIndex[2])));
  g.info.voxel_world_length = float(std::min(axisLen.x, std::min(axisLen.y, axisLen.z)));

  g.headers.assign(count, gpu::BrickHeader{EMBER_BRICK_NO_VOXELS, 0.0f, 0.0f, 0.0f, glm::vec4(0.0f), glm::vec4(0.0f), glm::uvec2(0u)});
  auto idx = [&](glm::ivec3 t) { return size_t(t.x) + size_t(dims.x) * (size_t(t.y) + size_t(dims.y) * size_t(t.z)); };
  std::vector<const SourceBrick*> sources(count, nullptr);
  for (auto& [coord, src] : field.bricks) sources[idx(coord - tableMin)] = &src;
  std::vector<float> ownMeanLuminance(count, 0.0f);
  auto luminance = [](float r, float gr, float b) { return 0.2126f * r + 0.7152f * gr + 0.0722f * b; };

  BrickGridStats& s = g.stats;
  std::vector<glm::vec4> block(EMBER_BRICK_APRON_VOXELS);
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x) {
        const glm::ivec3 t(x, y, z);
        gpu::BrickHeader& h = g.headers[idx(t)];
        // The 27 bricks the block reads: none with voxels or values, nothing to store.
        bool any = false;
        for (int dz = -1; dz <= 1 && !any; ++dz)
          for (int dy = -1; dy <= 1 && !any; ++dy)
            for (int dx = -1; dx <= 1 && !any; ++dx) {
              const glm::ivec3 n = t + glm::ivec3(dx, dy, dz);
              if (glm::any(glm::lessThan(n, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(n, dims))) continue;
              const SourceBrick* b = sources[idx(n)];
              any = b && !(b->constant && b->value == glm::vec4(0.0f));
            }
        RegionFacts facts;
        if (!any) {
          facts.addConstant(glm::vec4(0.0f));
          ++s.bricksEmpty;
        } else {
          for (int k = 0; k < EMBER_BRICK_APRON_VOXELS; ++k) {
            const glm::ivec3 a(k % 10, (k / 10) % 10, k / 100);
            block[size_t(k)] = sourceVoxel(sources, dims, 8 * t - 1 + a);
          }
          if (const SourceBrick* own = sources[idx(t)]) {
            double lum = 0.0;  // source values: a sampling weight, any positive value is unbiased
            for (int k = 0; k < 512; ++k) {
              const glm::vec4 v = own->constant ? own->value : own->voxels[size_t(k)];
              lum += luminance(v.y, v.z, v.w);
            }
            ownMeanLuminance[idx(t)] = float(lum / 512.0);
          }
          const bool constant = std::all_of(block.begin(), block.end(), [&](const glm::vec4& v) { return v == block[0]; });
          if (constant) {
            h.value_min = block[0];
            h.value_step = glm::vec4(0.0f);
            facts.addConstant(block[0]);
            for (int c = 0; c < 4; ++c) s.maxValue[c] = std::max(s.maxValue[c], block[0][c]);
            ++(block[0] == glm::vec4(0.0f) ? s.bricksEmpty : s.bricksConstant);
          } else {
            ++s.bricksWithVoxels;
            // A block index, not a word offset: 2^32 - 1 blocks (64 TiB of float blocks) fit the header.
            const size_t blockIndex = g.voxels.size() / wordsPerBrick;
            if (blockIndex >= size_t(EMBER_BRICK_NO_VOXELS)) throw std::runtime_error("more than 2^32 - 1 stored bricks");
            h.voxel_block = uint32_t(blockIndex);
            g.voxels.resize(g.voxels.size() + wordsPerBrick, 0u);
            uint32_t* words = g.voxels.data() + blockIndex * wordsPerBrick;
            glm::vec4 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
            for (auto& v : block) {
              lo = glm::min(lo, v);
              hi = glm::max(hi, v);
            }
            std::vector<glm::vec4> decoded(block);
            for (uint32_t c = 0; c < 4; ++c) {
              float step = 0.0f;
              if (storage == EMBER_STORAGE_FLOAT) {
                h.value_min[int(c)] = 0.0f;
                h.value_step[int(c)] = 1.0f;
              } else {
                step = (hi[int(c)] - lo[int(c)]) / float(quantLevels(storage));
                h.value_min[int(c)] = lo[int(c)];
                h.value_step[int(c)] = step;
              }
              for (uint32_t i = 0; i < uint32_t(EMBER_BRICK_APRON_VOXELS); ++i) {
                float v = block[i][int(c)];
                uint32_t& word = words[gpu::brick_voxel_word(storage, i, c)];
                if (storage == EMBER_STORAGE_FLOAT) {
                  std::memcpy(&word, &v, 4);
                } else {
                  uint32_t q = step > 0.0f ? uint32_t(std::lround((v - lo[int(c)]) / step)) : 0u;
                  q = std::min(q, quantLevels(storage));
                  decoded[i][int(c)] = gpu::quant_decode(lo[int(c)], step, q);
                  word |= q << gpu::brick_voxel_shift(storage, c);
                }
                s.maxQuantisationError[c] = std::max(s.maxQuantisationError[c], std::fabs(decoded[i][int(c)] - v));
                s.maxValue[c] = std::max(s.maxValue[c], decoded[i][int(c)]);
              }
            }
            for (int k = 0; k < EMBER_BRICK_APRON_VOXELS; ++k)
              facts.add(glm::ivec3(k % 10, (k / 10) % 10, k / 100) - 1, decoded[size_t(k)]);
          }
        }
        h.sigma_t_majorant = facts.maxSigma * kMajorantRounding * majorantScale;
        h.emission_bound = facts.maxEmission * kMajorantRounding;
        for (int filter = 0; filter < 2; ++filter) {
          const glm::ivec3 a = glm::clamp(facts.lo[filter], 0, 16), b = glm::clamp(facts.hi[filter], 0, 16);
          const bool empty = glm::any(glm::greaterThanEqual(a, b));
          uint32_t& box = h.active_box[filter];
          box = empty ? gpu::brick_active_box_pack(glm::uvec3(16), glm::uvec3(0))
                      : gpu::brick_active_box_pack(glm::uvec3(a), glm::uvec3(b));
          if (facts.vacuum[filter]) {
            box |= EMBER_BRICK_VACUUM_EMISSION;
            ++s.bricksVacuumEmission[filter];
          }
        }
        // Voxels emitting inside the medium, counted once each (through the brick that owns them).
        for (int k = 0; k < 512; ++k) {
          const glm::vec4 v = g.voxel(8 * t + glm::ivec3(k & 7, (k >> 3) & 7, k >> 6));
          if (v.x > 0.0f && (v.y > 0.0f || v.z > 0.0f || v.w > 0.0f)) ++s.voxelsEmittingInMedium;
        }
      }
  // Offset 0 is a valid block even when no brick stores one: the shaders read it
  // for constant bricks and select their value (lib/brick_grid.glsl).
  const uint64_t storedWords = g.voxels.size();
  if (g.voxels.empty()) g.voxels.assign(wordsPerBrick, 0u);

  // Emission distribution over the brick table: p_V per brick is the
  // probability the alias table realises, per world volume.
  g.brickWorldVolume = 512.0f * std::fabs(glm::determinant(glm::mat3(g.info.world_from_index)));
  std::vector<AliasEntry> entries;
  for (size_t i = 0; i < count; ++i)
    if (g.headers[i].emission_bound > 0.0f)
      entries.push_back({uint32_t(i), double(ownMeanLuminance[i]) + 0.05 * double(g.headers[i].emission_bound)});
  AliasTable dist = buildAliasTable(entries);
  g.emission = std::move(dist.slots);
  for (size_t k = 0; k < entries.size(); ++k)
    g.headers[entries[k].index].emission_pdf = float(dist.probability[k] / double(g.brickWorldVolume));
  s.bricksTotal = count;
  s.headerBytes = count * sizeof(gpu::BrickHeader);
  s.voxelBytes = storedWords * 4;
  glm::dvec3 ext = glm::dvec3(field.voxelMax - field.voxelMin + 1);
  s.denseFloatBytes = field.voxelMax.x >= field.voxelMin.x ? uint64_t(ext.x * ext.y * ext.z * 4.0 * 4.0) : 0;
  return g;
}

}  // namespace ember
