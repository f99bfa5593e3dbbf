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

// BrickHeader.active_box of every brick: filtered sigma_t is non-zero only within
// one voxel of a voxel with sigma_t > 0 (trilinear support) or half a voxel
// (nearest), so the box is the union of the 27 neighbours' non-zero voxel boxes,
// grown by that much and clipped to the brick's region [8b-0.5, 8b+7.5].
//
// Also EMBER_BRICK_VACUUM_EMISSION: a voxel (decoded, as the shaders read it)
// with sigma_t = 0 and k_e > 0. Filtered sigma_t vanishes on a ray piece only
// where every voxel it interpolates has sigma_t = 0, so emission there comes
// from such a voxel: nearest reads the brick's own voxels, trilinear also its
// neighbours' (the flag is ORed over the 27, a superset).
void setActiveBoxes(BrickGrid& g, glm::ivec3 dims) {
  auto idx = [&](glm::ivec3 t) { return size_t(t.x) + size_t(dims.x) * (size_t(t.y) + size_t(dims.y) * size_t(t.z)); };
  const size_t count = size_t(dims.x) * dims.y * dims.z;
  std::vector<glm::ivec3> lo(count, glm::ivec3(INT32_MAX)), hi(count, glm::ivec3(INT32_MIN));
  std::vector<uint8_t> vacuum(count, 0);
  auto emits = [](glm::vec4 v) { return v.y > 0.0f || v.z > 0.0f || v.w > 0.0f; };
  auto emitsInVacuum = [&](glm::vec4 v) { return v.x == 0.0f && emits(v); };
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x) {
        glm::ivec3 t(x, y, z);
        const gpu::BrickHeader& h = g.headers[idx(t)];
        if (h.voxel_offset == EMBER_BRICK_NO_VOXELS) {
          if (h.value_min.x > 0.0f) lo[idx(t)] = 8 * t, hi[idx(t)] = 8 * t + 7;
          vacuum[idx(t)] = emitsInVacuum(h.value_min);
          if (h.value_min.x > 0.0f && emits(h.value_min)) g.stats.voxelsEmittingInMedium += 512;
          continue;
        }
        for (int k = 0; k < 512; ++k) {
          glm::ivec3 v = 8 * t + glm::ivec3(k & 7, (k >> 3) & 7, k >> 6);
          glm::vec4 value = g.voxel(v);
          if (value.x > 0.0f) lo[idx(t)] = glm::min(lo[idx(t)], v), hi[idx(t)] = glm::max(hi[idx(t)], v);
          if (emitsInVacuum(value)) vacuum[idx(t)] = 1;
          if (value.x > 0.0f && emits(value)) ++g.stats.voxelsEmittingInMedium;
        }
      }
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x) {
        glm::ivec3 t(x, y, z);
        // Half-voxel units from the region's low corner 8t - 0.5: bound v +- r is 2(v - 8t) + 1 +- 2r.
        for (int filter = 0; filter < 2; ++filter) {
          const int reach = filter == 0 ? 1 : 2;  // 2r: nearest half a voxel, trilinear one voxel
          glm::ivec3 a(INT32_MAX), b(INT32_MIN);
          bool vacuumEmission = filter == EMBER_FILTER_NEAREST && vacuum[idx(t)];
          for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                glm::ivec3 n = t + glm::ivec3(dx, dy, dz);
                if (glm::any(glm::lessThan(n, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(n, dims))) continue;
                if (filter == EMBER_FILTER_TRILINEAR && vacuum[idx(n)]) vacuumEmission = true;
                if (lo[idx(n)].x > hi[idx(n)].x) continue;
                a = glm::min(a, 2 * (lo[idx(n)] - 8 * t) + 1 - reach);
                b = glm::max(b, 2 * (hi[idx(n)] - 8 * t) + 1 + reach);
              }
          a = glm::clamp(a, 0, 16);
          b = glm::clamp(b, 0, 16);
          bool empty = glm::any(glm::greaterThanEqual(a, b));
          uint32_t& box = g.headers[idx(t)].active_box[filter];
          box = empty ? gpu::brick_active_box_pack(glm::uvec3(16), glm::uvec3(0))
                      : gpu::brick_active_box_pack(glm::uvec3(a), glm::uvec3(b));
          if (vacuumEmission) {
            box |= EMBER_BRICK_VACUUM_EMISSION;
            ++g.stats.bricksVacuumEmission[filter];
          }
        }
      }
}

}  // namespace

glm::vec4 BrickGrid::voxel(glm::ivec3 v) const {
  glm::ivec3 b(v.x >> 3, v.y >> 3, v.z >> 3);
  glm::uvec3 d = info.brick_dims;
  if (b.x < 0 || b.y < 0 || b.z < 0 || uint32_t(b.x) >= d.x || uint32_t(b.y) >= d.y || uint32_t(b.z) >= d.z)
    return glm::vec4(0.0f);
  const gpu::BrickHeader& h = headers[size_t(b.x) + d.x * (size_t(b.y) + d.y * size_t(b.z))];
  if (h.voxel_offset == EMBER_BRICK_NO_VOXELS) return h.value_min;
  uint32_t i = uint32_t((v.x & 7) + 8 * ((v.y & 7) + 8 * (v.z & 7)));
  glm::vec4 out;
  for (uint32_t c = 0; c < 4; ++c) {
    uint32_t word = voxels[h.voxel_offset + gpu::brick_voxel_word(storage, i, c)];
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
  const uint32_t wordsPerBrick = 512u * gpu::brick_words_per_voxel(storage);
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
  std::vector<float> ownMaxSigma(count, 0.0f), ownMaxEmission(count, 0.0f), ownMeanLuminance(count, 0.0f);
  auto luminance = [](float r, float gr, float b) { return 0.2126f * r + 0.7152f * gr + 0.0722f * b; };

  BrickGridStats& s = g.stats;
  for (auto& [coord, src] : field.bricks) {
    glm::ivec3 t = coord - tableMin;
    gpu::BrickHeader& h = g.headers[idx(t)];
    if (src.constant || std::all_of(src.voxels.begin(), src.voxels.end(), [&](const glm::vec4& v) { return v == src.voxels[0]; })) {
      glm::vec4 v = src.constant ? src.value : src.voxels[0];
      h.value_min = v;
      h.value_step = glm::vec4(0.0f);
      ownMaxSigma[idx(t)] = v.x;
      ownMaxEmission[idx(t)] = gpu::max_component(glm::vec3(v.y, v.z, v.w));
      ownMeanLuminance[idx(t)] = luminance(v.y, v.z, v.w);
      for (int c = 0; c < 4; ++c) s.maxValue[c] = std::max(s.maxValue[c], v[c]);
      continue;
    }
    h.voxel_offset = uint32_t(g.voxels.size());
    g.voxels.resize(g.voxels.size() + wordsPerBrick, 0u);
    uint32_t* block = g.voxels.data() + h.voxel_offset;
    glm::vec4 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
    for (auto& v : src.voxels) {
      lo = glm::min(lo, v);
      hi = glm::max(hi, v);
    }
    float maxSigma = 0.0f, maxEmission = 0.0f;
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
      for (uint32_t i = 0; i < 512; ++i) {
        float v = src.voxels[i][int(c)];
        float decoded = v;
        uint32_t& word = block[gpu::brick_voxel_word(storage, i, c)];
        if (storage == EMBER_STORAGE_FLOAT) {
          std::memcpy(&word, &v, 4);
        } else {
          uint32_t q = step > 0.0f ? uint32_t(std::lround((v - lo[int(c)]) / step)) : 0u;
          q = std::min(q, quantLevels(storage));
          decoded = gpu::quant_decode(lo[int(c)], step, q);
          word |= q << gpu::brick_voxel_shift(storage, c);
        }
        s.maxQuantisationError[c] = std::max(s.maxQuantisationError[c], std::fabs(decoded - v));
        s.maxValue[c] = std::max(s.maxValue[c], decoded);
        if (c == 0) maxSigma = std::max(maxSigma, decoded);
        else maxEmission = std::max(maxEmission, decoded);
      }
    }
    ownMaxSigma[idx(t)] = maxSigma;
    ownMaxEmission[idx(t)] = maxEmission;
    double lum = 0.0;
    for (auto& v : src.voxels) lum += luminance(v.y, v.z, v.w);  // source values: a sampling weight, any positive value is unbiased
    ownMeanLuminance[idx(t)] = float(lum / 512.0);
  }

  // A brick's region is [8b-0.5, 8b+7.5]; filtered values there use voxels
  // 8b-1 .. 8b+8, so the bound is the maximum over the 27 neighbouring bricks.
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x) {
        float ms = 0.0f, me = 0.0f;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              glm::ivec3 n(x + dx, y + dy, z + dz);
              if (glm::any(glm::lessThan(n, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(n, dims))) continue;
              ms = std::max(ms, ownMaxSigma[idx(n)]);
              me = std::max(me, ownMaxEmission[idx(n)]);
            }
        gpu::BrickHeader& h = g.headers[idx({x, y, z})];
        h.sigma_t_majorant = ms * kMajorantRounding * majorantScale;
        h.emission_bound = me * kMajorantRounding;
        bool empty = h.voxel_offset == EMBER_BRICK_NO_VOXELS && h.value_min == glm::vec4(0.0f);
        if (h.voxel_offset != EMBER_BRICK_NO_VOXELS) ++s.bricksWithVoxels;
        else if (empty) ++s.bricksEmpty;
        else ++s.bricksConstant;
      }
  setActiveBoxes(g, dims);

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
  s.voxelBytes = g.voxels.size() * 4;
  glm::dvec3 ext = glm::dvec3(field.voxelMax - field.voxelMin + 1);
  s.denseFloatBytes = field.voxelMax.x >= field.voxelMin.x ? uint64_t(ext.x * ext.y * ext.z * 4.0 * 4.0) : 0;
  return g;
}

}  // namespace ember
