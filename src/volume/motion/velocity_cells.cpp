#include "volume/motion/velocity_cells.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "io/hasher.h"
#include "sampling/alias_table.h"

namespace ember {
namespace {

// Mean of the velocity at the eight octant centres of brick c's region [8c - 0.5, 8c + 7.5].
glm::dvec3 cellVelocity(const VelocitySampler& velocity, glm::ivec3 c) {
  const glm::dvec3 base = glm::dvec3(c * 8) + 1.5;
  glm::dvec3 sum(0.0);
  for (int k = 0; k < 8; ++k) sum += velocity(base + 4.0 * glm::dvec3(k & 1, (k >> 1) & 1, (k >> 2) & 1));
  return sum / 8.0;
}

// v with its length limited to `limit` (> 0); `clamped` says whether it was.
glm::dvec3 limitSpeed(glm::dvec3 v, double limit, bool& clamped) {
  const double s = glm::length(v);
  clamped = limit > 0.0 && s > limit;
  return clamped ? v * (limit / s) : v;
}

// f(c) for every brick coordinate c of the box [lo, hi), z slabs in parallel.
template <class F>
void forEachCellZ(glm::ivec3 lo, glm::ivec3 hi, F f) {
  tbb::parallel_for(tbb::blocked_range<int>(lo.z, hi.z), [&](const tbb::blocked_range<int>& r) {
    for (int z = r.begin(); z != r.end(); ++z)
      for (int y = lo.y; y < hi.y; ++y)
        for (int x = lo.x; x < hi.x; ++x) f(glm::ivec3(x, y, z));
  });
}

}  // namespace

uint64_t VelocityCells::contentHash() const {
  Hasher h;
  h.addValue(cellMin);
  h.addValue(dims);
  h.add(cells);
  h.add(emission);
  return h.digest();
}

VelocityCells buildVelocityCells(const BrickGrid& grid, const VelocitySampler& velocity, const VelocityCellOptions& options) {
  VelocityCells out;
  const glm::ivec3 tableDims(grid.table.dims);
  const double tMax = std::max(std::fabs(double(options.shutter.x)), std::fabs(double(options.shutter.y)));

  // The table's cells first: their largest speed (after the clamp) is the radius's.
  const size_t tableCells = size_t(grid.table.bricks());
  std::vector<glm::dvec3> inner(tableCells);
  std::vector<uint8_t> innerClamped(tableCells, 0);
  std::vector<double> innerRaw(tableCells, 0.0);
  auto tableIndex = [&](glm::ivec3 b) { return size_t(b.x) + size_t(tableDims.x) * (size_t(b.y) + size_t(tableDims.y) * size_t(b.z)); };
  forEachCellZ(glm::ivec3(0), tableDims, [&](glm::ivec3 b) {
    bool clamped;
    const glm::dvec3 raw = cellVelocity(velocity, b);
    innerRaw[tableIndex(b)] = glm::length(raw);
    inner[tableIndex(b)] = limitSpeed(raw, options.maxSpeed, clamped);
    innerClamped[tableIndex(b)] = clamped;
  });
  double speed = 0.0;
  for (size_t i = 0; i < tableCells; ++i) {
    speed = std::max(speed, glm::length(inner[i]));
    out.rawMaxSpeed = std::max(out.rawMaxSpeed, innerRaw[i]);
    out.clampedCells += innerClamped[i];
  }
  out.maxSpeed = speed;
  out.radius = speed * tMax;
  out.marginBricks = out.radius > 0.0 && options.growMargin ? int(std::ceil(out.radius / 8.0)) : 0;
  const int m = out.marginBricks;
  out.cellMin = glm::ivec3(-m);
  out.dims = glm::uvec3(tableDims + 2 * m);
  const glm::ivec3 dims(out.dims);
  auto cellIndex = [&](glm::ivec3 c) {
    const glm::ivec3 q = c - out.cellMin;
    return size_t(q.x) + size_t(dims.x) * (size_t(q.y) + size_t(dims.y) * size_t(q.z));
  };

  // Every cell: the table's as sampled, the margin's clamped to the table's
  // largest speed (so the radius, and with it the margin, holds for them too).
  out.cells.assign(size_t(dims.x) * dims.y * dims.z, gpu::VelocityCell{});
  std::vector<uint8_t> marginClamped(out.cells.size(), 0);
  forEachCellZ(out.cellMin, out.cellMin + dims, [&](glm::ivec3 c) {
    const size_t i = cellIndex(c);
    glm::dvec3 v;
    if (grid.table.inside(c)) {
      v = inner[tableIndex(c)];
    } else {
      bool clamped;
      v = limitSpeed(cellVelocity(velocity, c), options.maxSpeed, clamped);
      bool bounded;
      v = limitSpeed(v, speed, bounded);
      marginClamped[i] = clamped || bounded;
    }
    out.cells[i].velocity = glm::vec3(v);
  });
  for (size_t i = 0; i < out.cells.size(); ++i) out.clampedCells += marginClamped[i];

  // Seams: where neighbouring cells' shifts differ, the blurred field tears by the difference.
  for (int z = 0; z < tableDims.z; ++z)
    for (int y = 0; y < tableDims.y; ++y)
      for (int x = 0; x < tableDims.x; ++x) {
        const glm::ivec3 a(x, y, z);
        const gpu::BrickHeader& ha = grid.table.at(a);
        for (int axis = 0; axis < 3; ++axis) {
          glm::ivec3 b = a;
          b[axis] += 1;
          if (!grid.table.inside(b)) continue;
          const gpu::BrickHeader& hb = grid.table.at(b);
          const bool content = ha.sigma_t_majorant > 0.0f || ha.emission_bound > 0.0f || hb.sigma_t_majorant > 0.0f ||
                               hb.emission_bound > 0.0f;
          if (content)
            out.maxSeam = std::max(out.maxSeam, glm::length(inner[tableIndex(a)] - inner[tableIndex(b)]) * tMax);
        }
      }

  // p_V over the cells: each cell weighted by the largest static p_V in its
  // swept region (lookups in cell c at time t read the static field at
  // region(c) - v t, through the static bricks whose regions hold those points).
  // The same max filter gives each cell's bounds of the blurred field (majorant,
  // emission bound, vacuum-emission flags), which walks read where the static
  // bricks' would be (lib/velocity.glsl).
  // Each of the shutter's EMBER_VELOCITY_TIME_SLICES slices gets its own
  // bounds (walks read the path's slice's, lib/velocity.glsl); the whole
  // shutter's are their largest (the slices' sweeps cover its sweep). The
  // slices' shifts are padded by 1e-3 voxels so a time rounded into the
  // neighbouring slice still reads within the slice's sweep.
  std::vector<double> weight(out.cells.size(), 0.0);
  const uint32_t vacuum = EMBER_BRICK_VACUUM_EMISSION;
  const uint32_t wholeRegion = gpu::brick_active_box_pack(glm::uvec3(0), glm::uvec3(16));
  constexpr int kSlices = EMBER_VELOCITY_TIME_SLICES;
  forEachCellZ(out.cellMin, out.cellMin + dims, [&](glm::ivec3 c) {
    gpu::VelocityCell& cell = out.cells[cellIndex(c)];
    const glm::dvec3 v(cell.velocity);
    double w = 0.0;
    glm::uvec2 flags(0u);
    for (int k = 0; k < kSlices; ++k) {
      const double ta = options.shutter.x + (options.shutter.y - options.shutter.x) * double(k) / kSlices;
      const double tb = options.shutter.x + (options.shutter.y - options.shutter.x) * double(k + 1) / kSlices;
      const glm::dvec3 s0 = -v * ta, s1 = -v * tb;
      const glm::dvec3 lo = glm::dvec3(c * 8) - 0.5 + glm::min(s0, s1) - 1e-3, hi = glm::dvec3(c * 8) + 7.5 + glm::max(s0, s1) + 1e-3;
      const glm::ivec3 b0 = glm::max(glm::ivec3(glm::floor((lo + 0.5) / 8.0)), glm::ivec3(0));
      const glm::ivec3 b1 = glm::min(glm::ivec3(glm::floor((hi + 0.5) / 8.0)), tableDims - 1);
      float majorant = 0.0f, emission = 0.0f;
      for (int z = b0.z; z <= b1.z; ++z)
        for (int y = b0.y; y <= b1.y; ++y)
          for (int x = b0.x; x <= b1.x; ++x) {
            const gpu::BrickHeader& h = grid.table.at(glm::ivec3(x, y, z));
            w = std::max(w, double(h.emission_pdf));
            majorant = std::max(majorant, h.sigma_t_majorant);
            emission = std::max(emission, h.emission_bound);
            flags |= h.active_box & glm::uvec2(vacuum);
          }
      cell.slice_majorant[k] = majorant;
      cell.slice_emission_bound[k] = emission;
      cell.sigma_t_majorant = std::max(cell.sigma_t_majorant, majorant);
      cell.emission_bound = std::max(cell.emission_bound, emission);
    }
    cell.active_box = glm::uvec2(wholeRegion) | flags;
    if (!options.dilateEmission) w = grid.table.inside(c) ? double(grid.table.at(c).emission_pdf) : 0.0;
    weight[cellIndex(c)] = w;
  });
  std::vector<AliasEntry> entries;
  for (size_t i = 0; i < weight.size(); ++i)
    if (weight[i] > 0.0) entries.push_back({uint32_t(i), weight[i]});
  out.emittingCells = entries.size();
  if (!entries.empty()) {
    AliasTable dist = buildAliasTable(entries);
    out.emission = std::move(dist.slots);
    for (size_t k = 0; k < entries.size(); ++k)
      out.cells[entries[k].index].emission_pdf = float(dist.probability[k] / double(grid.brickWorldVolume));
  }
  return out;
}

}  // namespace ember
