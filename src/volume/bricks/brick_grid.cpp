#include "volume/bricks/brick_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "io/hasher.h"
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
    // k_e may be negative in a channel (Cycles' blackbody fit below ~1900 K, kept
    // under convention "blender"): bounds are of |k_e|.
    const bool emits = value.y != 0.0f || value.z != 0.0f || value.w != 0.0f;
    maxSigma = std::max(maxSigma, value.x);
    maxEmission = std::max(maxEmission, gpu::max_component(glm::abs(glm::vec3(value.y, value.z, value.w))));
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

// Three source slabs around table slab z, as pointers over the table's (x, y)
// (null: zero): what one table slab's blocks read.
struct SlabWindow {
  glm::ivec3 dims, tableMin;
  BrickSlab slabs[3];                         // source slabs z - 1, z, z + 1 (table coordinates)
  std::vector<const SourceBrick*> lookup[3];  // dims.x * dims.y each

  void fill(int k, const VolumeField& field, int tableZ) {
    field.slab(tableMin.z + tableZ, slabs[k]);
    lookup[k].assign(size_t(dims.x) * size_t(dims.y), nullptr);
    for (auto& [c, b] : slabs[k]) lookup[k][size_t(c.x - tableMin.x) + size_t(dims.x) * size_t(c.y - tableMin.y)] = &b;
  }
  // Moves the window up one slab and reads the new top one.
  void advance(const VolumeField& field, int tableZ) {
    std::swap(slabs[0], slabs[1]);
    std::swap(lookup[0], lookup[1]);
    std::swap(slabs[1], slabs[2]);
    std::swap(lookup[1], lookup[2]);
    fill(2, field, tableZ + 1);
  }
  // Source brick of table brick (x, y, z + dz), dz in [-1, 1].
  const SourceBrick* at(int x, int y, int dz) const {
    if (x < 0 || y < 0 || x >= dims.x || y >= dims.y) return nullptr;
    return lookup[dz + 1][size_t(x) + size_t(dims.x) * size_t(y)];
  }
  // Voxel v relative to the table slab's low corner (8x, 8y, 8z) - v.z in [-8, 15].
  glm::vec4 voxel(glm::ivec3 v) const {
    const SourceBrick* b = at(v.x >> 3, v.y >> 3, v.z >> 3);
    if (!b) return glm::vec4(0.0f);
    if (b->constant) return b->value;
    return b->voxels[size_t((v.x & 7) + 8 * ((v.y & 7) + 8 * (v.z & 7)))];
  }
};

// One table brick as built: its header, its block's words (when stored) and
// what it adds to the grid's statistics.
struct BuiltBrick {
  gpu::BrickHeader header;
  bool stored = false;
  float ownMeanLuminance = 0.0f;
  uint64_t emittingInMedium = 0;
};

// Adds the counts and maxima of `o` (one row's bricks) into `s`.
void addStats(BrickGridStats& s, const BrickGridStats& o) {
    s.bricksWithVoxels += o.bricksWithVoxels;
    s.bricksConstant += o.bricksConstant;
    s.bricksEmpty += o.bricksEmpty;
    for (int c = 0; c < 4; ++c) {
      s.maxQuantisationError[c] = std::max(s.maxQuantisationError[c], o.maxQuantisationError[c]);
      s.maxValue[c] = std::max(s.maxValue[c], o.maxValue[c]);
    }
    for (int f = 0; f < 2; ++f) s.bricksVacuumEmission[f] += o.bricksVacuumEmission[f];
    s.voxelsEmittingInMedium += o.voxelsEmittingInMedium;
}

// Builds table brick (x, y) of the window's slab: header, block words into
// `words` (brick_block_words(storage) of them) when stored, statistics into `s`.
BuiltBrick buildBrick(const SlabWindow& w, int x, int y, uint32_t storage, float majorantScale, std::vector<glm::vec4>& block,
                      std::vector<glm::vec4>& decoded, uint32_t* words, BrickGridStats& s) {
  BuiltBrick out;
  gpu::BrickHeader& h = out.header;
  h = emptyBrickHeader();
  // The 27 bricks the block reads: none with voxels or values, nothing to store.
  bool any = false;
  for (int dz = -1; dz <= 1 && !any; ++dz)
    for (int dy = -1; dy <= 1 && !any; ++dy)
      for (int dx = -1; dx <= 1 && !any; ++dx) {
        const SourceBrick* b = w.at(x + dx, y + dy, dz);
        any = b && !(b->constant && b->value == glm::vec4(0.0f));
      }
  auto luminance = [](float r, float gr, float b) { return 0.2126f * r + 0.7152f * gr + 0.0722f * b; };
  RegionFacts facts;
  if (!any) {
    facts.addConstant(glm::vec4(0.0f));
    ++s.bricksEmpty;
  } else {
    for (int k = 0; k < EMBER_BRICK_APRON_VOXELS; ++k) {
      const glm::ivec3 a(k % 10, (k / 10) % 10, k / 100);
      block[size_t(k)] = w.voxel(glm::ivec3(8 * x, 8 * y, 0) - 1 + a);
    }
    if (const SourceBrick* own = w.at(x, y, 0)) {
      double lum = 0.0;  // source values: a sampling weight, any positive value is unbiased
      for (int k = 0; k < 512; ++k) {
        const glm::vec4 v = own->constant ? own->value : own->voxels[size_t(k)];
        lum += luminance(v.y, v.z, v.w);
      }
      out.ownMeanLuminance = float(std::max(lum, 0.0) / 512.0);  // a weight: signed channels can make it negative
    }
    const bool constant = std::all_of(block.begin(), block.end(), [&](const glm::vec4& v) { return v == block[0]; });
    if (constant) {
      h.value_min = block[0];
      h.value_step = glm::vec4(0.0f);
      facts.addConstant(block[0]);
      for (int c = 0; c < 4; ++c) s.maxValue[c] = std::max(s.maxValue[c], std::fabs(block[0][c]));
      ++(block[0] == glm::vec4(0.0f) ? s.bricksEmpty : s.bricksConstant);
      const glm::vec4 v = block[0];
      if (v.x > 0.0f && (v.y != 0.0f || v.z != 0.0f || v.w != 0.0f)) out.emittingInMedium = 512;
    } else {
      ++s.bricksWithVoxels;
      out.stored = true;
      std::fill(words, words + gpu::brick_block_words(storage), 0u);
      glm::vec4 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
      for (auto& v : block) {
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
      }
      decoded = block;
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
          s.maxValue[c] = std::max(s.maxValue[c], std::fabs(decoded[i][int(c)]));
        }
      }
      for (int k = 0; k < EMBER_BRICK_APRON_VOXELS; ++k) {
        const glm::ivec3 u = glm::ivec3(k % 10, (k / 10) % 10, k / 100) - 1;
        const glm::vec4 v = decoded[size_t(k)];
        facts.add(u, v);
        // Voxels emitting inside the medium, counted once each (through the brick that owns them).
        const bool own = glm::all(glm::greaterThanEqual(u, glm::ivec3(0))) && glm::all(glm::lessThan(u, glm::ivec3(8)));
        if (own && v.x > 0.0f && (v.y != 0.0f || v.z != 0.0f || v.w != 0.0f)) ++out.emittingInMedium;
      }
    }
  }
  h.sigma_t_majorant = facts.maxSigma * kMajorantRounding * majorantScale;
  h.emission_bound = facts.maxEmission * kMajorantRounding;
  for (int filter = 0; filter < 2; ++filter) {
    const glm::ivec3 a = glm::clamp(facts.lo[filter], 0, 16), b = glm::clamp(facts.hi[filter], 0, 16);
    const bool empty = glm::any(glm::greaterThanEqual(a, b));
    uint32_t& box = h.active_box[filter];
    box = empty ? gpu::brick_active_box_pack(glm::uvec3(16), glm::uvec3(0)) : gpu::brick_active_box_pack(glm::uvec3(a), glm::uvec3(b));
    if (facts.vacuum[filter]) {
      box |= EMBER_BRICK_VACUUM_EMISSION;
      ++s.bricksVacuumEmission[filter];
    }
  }
  s.voxelsEmittingInMedium += out.emittingInMedium;
  return out;
}

}  // namespace

uint64_t BrickGrid::contentHash() const {
  if (knownContentHash) return *knownContentHash;
  return contentHashWithPool(poolHash(voxels));
}

uint64_t BrickGrid::contentHashWithPool(uint64_t poolDigest) const {
  Hasher h;
  h.addValue(info);
  h.addValue(table.dims);
  h.add(table.nodes);
  h.add(table.headers);
  h.add(emission);
  h.addValue(poolDigest);
  return h.digest();
}

uint64_t poolHash(const BlockPool& pool) {
  Hasher h;
  pool.forEachRun(0, pool.blocks(), [&](uint64_t, uint64_t n, const uint32_t* w) { h.addBytes(w, n * pool.wordsPerBlock() * 4ull); });
  return h.digest();
}

glm::vec4 BrickGrid::voxel(glm::ivec3 v) const { return voxelThrough(glm::ivec3(v.x >> 3, v.y >> 3, v.z >> 3), v); }

glm::vec4 BrickGrid::voxelThrough(glm::ivec3 b, glm::ivec3 v) const {
  if (!table.inside(b)) return glm::vec4(0.0f);
  const gpu::BrickHeader& h = table.at(b);
  if (h.voxel_block == EMBER_BRICK_NO_VOXELS) return h.value_min;
  const glm::ivec3 a = v - 8 * b + 1;
  if (glm::any(glm::lessThan(a, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(a, glm::ivec3(EMBER_BRICK_APRON_SIZE))))
    throw std::logic_error("BrickGrid::voxelThrough: voxel outside the brick's block");
  const uint32_t i = gpu::brick_apron_index(a);
  glm::vec4 out;
  for (uint32_t c = 0; c < 4; ++c) {
    uint32_t word = voxels.word(h.voxel_block, gpu::brick_voxel_word(storage, i, c));
    if (storage == EMBER_STORAGE_FLOAT) {
      std::memcpy(&out[int(c)], &word, 4);
    } else {
      uint32_t q = (word >> gpu::brick_voxel_shift(storage, c)) & gpu::brick_quant_mask(storage);
      out[int(c)] = gpu::quant_decode(h.value_min[int(c)], h.value_step[int(c)], q);
    }
  }
  return out;
}

BrickGrid buildBrickGrid(const VolumeField& field, uint32_t storage, float majorantScale, BlockPool::SegmentSink sink) {
  BrickGrid g;
  g.storage = storage;
  const uint32_t wordsPerBrick = gpu::brick_block_words(storage);
  g.info.words_per_voxel = gpu::brick_words_per_voxel(storage);
  g.voxels = sink ? BlockPool(wordsPerBrick, std::move(sink)) : BlockPool(wordsPerBrick);

  glm::ivec3 bmin(0), bmax(-1);
  if (!field.empty()) bmin = field.brickMin, bmax = field.brickMax;
  // One empty brick of margin per side: trilinear filtering reaches half a voxel
  // beyond the outermost voxels, and the DDA needs nothing outside the table.
  glm::ivec3 tableMin = bmin - 1;
  glm::ivec3 dims = bmax - bmin + 3;
  uint64_t count = uint64_t(dims.x) * uint64_t(dims.y) * uint64_t(dims.z);
  // Alias slots and the shaders name a brick by its dense index in 32 bits.
  if (count >= (uint64_t(1) << 32))
    throw std::runtime_error(fmt::format("brick table of {}x{}x{} bricks: more than 2^32", dims.x, dims.y, dims.z));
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

  BrickTableBuilder table(g.info.brick_dims);
  std::vector<gpu::BrickHeader> slab(size_t(dims.x) * size_t(dims.y));
  // Emission sampling weights of the bricks that can emit, by dense index.
  std::vector<AliasEntry> entries;
  BrickGridStats& s = g.stats;

  // Slab by slab (table z), each slab's rows in parallel; blocks are appended in
  // table order, so the pool is the same whatever the thread count.
  SlabWindow w;
  w.dims = dims;
  w.tableMin = tableMin;
  w.fill(0, field, -1);
  w.fill(1, field, 0);
  w.fill(2, field, 1);
  struct Row {
    std::vector<BuiltBrick> bricks;
    std::vector<uint32_t> words;  // stored bricks' blocks, in x order
    BrickGridStats stats;
  };
  std::vector<Row> rows(size_t(dims.y));
  for (int z = 0; z < dims.z; ++z) {
    if (z > 0) w.advance(field, z);
    tbb::parallel_for(tbb::blocked_range<int>(0, dims.y), [&](const tbb::blocked_range<int>& r) {
      std::vector<glm::vec4> block(EMBER_BRICK_APRON_VOXELS), decoded;
      std::vector<uint32_t> words(wordsPerBrick);
      for (int y = r.begin(); y != r.end(); ++y) {
        Row& row = rows[size_t(y)];
        row.bricks.clear();
        row.words.clear();
        row.stats = BrickGridStats{};
        for (int x = 0; x < dims.x; ++x) {
          row.bricks.push_back(buildBrick(w, x, y, storage, majorantScale, block, decoded, words.data(), row.stats));
          if (row.bricks.back().stored) row.words.insert(row.words.end(), words.begin(), words.end());
        }
      }
    });
    for (int y = 0; y < dims.y; ++y) {
      Row& row = rows[size_t(y)];
      addStats(s, row.stats);
      size_t stored = 0;
      for (int x = 0; x < dims.x; ++x) {
        BuiltBrick& b = row.bricks[size_t(x)];
        const size_t i = size_t(x) + size_t(dims.x) * (size_t(y) + size_t(dims.y) * size_t(z));
        if (b.stored) {
          // A block index, not a word offset: 2^32 - 1 blocks (64 TiB of float blocks) fit the header.
          const uint64_t blockIndex = g.voxels.append(row.words.data() + stored++ * wordsPerBrick);
          if (blockIndex >= uint64_t(EMBER_BRICK_NO_VOXELS)) throw std::runtime_error("more than 2^32 - 1 stored bricks");
          b.header.voxel_block = uint32_t(blockIndex);
        }
        slab[size_t(x) + size_t(dims.x) * size_t(y)] = b.header;
        if (b.header.emission_bound > 0.0f)
          entries.push_back({uint32_t(i), double(b.ownMeanLuminance) + 0.05 * double(b.header.emission_bound)});
      }
    }
    table.addSlab(slab.data());
  }
  g.table = table.finish();
  // Offset 0 is a valid block even when no brick stores one: the shaders read it
  // for constant bricks and select their value (lib/brick_grid.glsl).
  const uint64_t storedWords = g.voxels.blocks() * wordsPerBrick;
  if (g.voxels.empty()) {
    std::vector<uint32_t> zero(wordsPerBrick, 0u);
    g.voxels.append(zero.data());
  }
  g.voxels.finish();

  // Emission distribution over the brick table: p_V per brick is the
  // probability the alias table realises, per world volume.
  g.brickWorldVolume = 512.0f * std::fabs(glm::determinant(glm::mat3(g.info.world_from_index)));
  AliasTable dist = buildAliasTable(entries);
  g.emission = std::move(dist.slots);
  for (size_t k = 0; k < entries.size(); ++k)
    g.table.stored(g.table.coord(entries[k].index)).emission_pdf = float(dist.probability[k] / double(g.brickWorldVolume));
  s.bricksTotal = count;
  s.headerBytes = g.table.bytes();
  s.denseHeaderBytes = count * sizeof(gpu::BrickHeader);
  s.voxelBytes = storedWords * 4;
  glm::dvec3 ext = glm::dvec3(field.voxelMax - field.voxelMin + 1);
  s.denseFloatBytes = field.voxelMax.x >= field.voxelMin.x ? uint64_t(ext.x * ext.y * ext.z * 4.0 * 4.0) : 0;
  return g;
}

}  // namespace ember
