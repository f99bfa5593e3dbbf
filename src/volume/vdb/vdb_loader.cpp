#include "volume/vdb/vdb_loader.h"

#include <fmt/format.h>
#include <openvdb/openvdb.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/tools/Count.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <sys/resource.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <array>
#include <mutex>
#include <new>
#include <string>
#include <tuple>

#include "shared/sampling.h"
#include "volume/emission/blackbody.h"
#include "volume/vdb/grid_names.h"
#include "volume/vdb/grid_resampling.h"

namespace ember {
namespace {

void initOpenVdb() {
  static std::once_flag once;
  std::call_once(once, [] {
    openvdb::initialize();
    // A file's "file_delayed_load" metadata (per-leaf masks and sizes that speed up
    // skipping leaves) is trusted by OpenVDB: a corrupt one fails an assertion
    // (abort) in Debian's build. Unregistered, it reads as opaque metadata and a
    // leaf's flags and sizes come from the leaf itself, checked as they are read
    // (the fuzz test found this).
    openvdb::io::DelayedLoadMetadata::unregisterType();
  });
}

// OpenVDB trusts the lengths and counts it reads: a truncated or corrupt file can
// make it allocate gigabytes per string and loop for minutes (the fuzz test found
// this: half of explosion.vdb grew to 8 GiB and did not finish in 60 s). While
// OpenVDB reads, the address space is capped at what the process maps already plus
// 64 times the file and 1 GiB, so such an allocation throws std::bad_alloc instead.
class ReadMemoryCap {
 public:
  explicit ReadMemoryCap(const std::filesystem::path& file) {
    std::error_code ec;
    const uint64_t fileBytes = std::filesystem::file_size(file, ec);
    if (ec || getrlimit(RLIMIT_AS, &saved_) != 0) return;
    const uint64_t cap = mappedBytes() + 64 * fileBytes + (uint64_t(1) << 30);
    if (saved_.rlim_cur != RLIM_INFINITY && saved_.rlim_cur <= cap) return;
    rlimit l = saved_;
    l.rlim_cur = cap;
    active_ = setrlimit(RLIMIT_AS, &l) == 0;
  }
  ~ReadMemoryCap() {
    if (active_) setrlimit(RLIMIT_AS, &saved_);
  }
  ReadMemoryCap(const ReadMemoryCap&) = delete;
  ReadMemoryCap& operator=(const ReadMemoryCap&) = delete;

 private:
  static uint64_t mappedBytes() {  // VmSize of this process
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
      if (line.rfind("VmSize:", 0) == 0) return std::stoull(line.substr(7)) * 1024;
    return uint64_t(1) << 32;
  }
  rlimit saved_{};
  bool active_ = false;
};

// What a failed OpenVDB read says: a std::bad_alloc under the cap means a corrupt length.
std::string readFailure(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e)) return "truncated or corrupt: reading it asked for more memory than the file can hold";
  return e.what();
}

openvdb::io::File openFile(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw InputError(file.string() + ": VDB file not found");
  if (std::filesystem::is_directory(file, ec)) throw InputError(file.string() + ": is a directory, not a VDB file");
  initOpenVdb();
  openvdb::io::File f(file.string());
  try {
    ReadMemoryCap cap(file);
    // Delayed loading: a grid is read as its topology, each leaf's voxels from
    // the mapped file when first touched, so loading can drop a layer of leaves
    // once read and never hold a whole grid (docs/design.md, "Loading that
    // streams"). No private copy (OpenVDB copies files under 500 MB to /tmp
    // first): the file must not change while it loads, as with any mapping.
    f.setCopyMaxBytes(0);
    f.open(true);
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: not a readable VDB file ({})", file.string(), readFailure(e)));
  }
  return f;
}

glm::dmat4 toGlm(const openvdb::Mat4d& m) {
  // OpenVDB multiplies row vectors (v' = v M); glm column vectors (v' = G v): G = M^T,
  // which in glm's column-major indexing is G[i][j] = M(i, j). Kept in double.
  glm::dmat4 g;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) g[i][j] = m(i, j);
  return g;
}

// OpenVDB's delayed loading is not exception-safe: a leaf whose voxels fail to
// decode (a corrupt file) keeps its out-of-core flag over the values it had
// just allocated, and destroying its grid then frees those as file info (SEGV,
// found by fuzzing; an eager read throws cleanly). A grid that failed to load
// is therefore kept, never destroyed: the caller reports the file on one line.
void keepForever(openvdb::GridBase::ConstPtr grid) {
  static std::mutex m;
  static auto* kept = new std::vector<openvdb::GridBase::ConstPtr>();
  std::lock_guard<std::mutex> lock(m);
  kept->push_back(std::move(grid));
}

// Runs `read`, which reads leaves of `grid` on demand, under the read's memory
// cap (a corrupt leaf's lengths are read then); a failure keeps the grid and
// throws one line naming it.
template <class Read>
void readingLeaves(const openvdb::GridBase::Ptr& grid, const std::filesystem::path& file, const std::string& name, Read read) {
  try {
    ReadMemoryCap cap(file);
    read();
  } catch (const std::exception& e) {
    keepForever(grid);
    throw InputError(fmt::format("{}: grid \"{}\" cannot be read ({})", file.string(), name, readFailure(e)));
  }
}

// Reads every leaf of a grid now, for grids that are used whole (converted from
// double, turned to fog, resampled, sampled for velocity), or throws naming it.
void loadWhole(const openvdb::GridBase::Ptr& grid, const std::filesystem::path& file, const std::string& name) {
  readingLeaves(grid, file, name, [&] { grid->baseTree().readNonresidentBuffers(); });
}

// A grid as the file holds it (delayed loading: its topology; leaves are read when touched).
openvdb::GridBase::Ptr readGridNamed(openvdb::io::File& f, const std::filesystem::path& file, const std::string& name) {
  try {
    ReadMemoryCap cap(file);
    return f.readGrid(name);
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: grid \"{}\" cannot be read ({})", file.string(), name, readFailure(e)));
  }
}

struct Channel {
  openvdb::FloatGrid::Ptr grid;
  std::string name;
  // Its voxels are the file's, read on demand (delayed loading): its leaves may be
  // dropped once read and the grid read again. False for grids ember made
  // (converted from double, a level set turned to fog, resampled, refined): those
  // are whole in memory and read once.
  bool fromFile = false;
};

// Moves a grid's voxels to where its convention places them: voxel i at index
// i + placement (volume.voxelPlacement; Cycles 3.4's is 0.5), before the grid's own map.
void placeVoxels(openvdb::GridBase& grid, double placement) {
  if (placement != 0.0) grid.transform().preTranslate(openvdb::Vec3d(placement));
}

// Reads grid `requested` (for scene key `field`) as a float grid: double grids are
// converted (said through `warn`), level sets refused or turned into fog as the
// scene's volume.level_set says, its voxels placed by `placement`.

Channel readFloatGrid(openvdb::io::File& f, const std::filesystem::path& file, const std::string& requested,
                      const std::string& field, LevelSetMode levelSet, double placement,
                      const std::function<void(const std::string&)>& warn) {
  std::vector<std::string> names;
  for (auto it = f.beginName(); it != f.endName(); ++it) names.push_back(it.gridName());
  bool found = false;
  for (auto& n : names) found = found || n == requested;
  std::string name = requested;
  if (!found) {
    // Several grids share the name: OpenVDB calls them name[0], name[1], ...; take the first and say so.
    size_t count = 0;
    for (auto& n : names) count += n.rfind(requested + "[", 0) == 0 && n.back() == ']';
    for (auto& n : names) found = found || n == requested + "[0]";
    if (found) {
      name = requested + "[0]";
      warn(fmt::format("{}: {} grids are named \"{}\"; using the first, \"{}\" ({} = \"{}[1]\" picks the next)",
                       file.string(), count, requested, name, field, requested));
    }
  }
  if (!found) {
    std::string list;
    for (auto& n : names) list += (list.empty() ? "\"" : ", \"") + n + "\"";
    throw InputError(fmt::format("{}: no grid named \"{}\" ({}; found: {})", file.string(), name, field,
                                 list.empty() ? "no grids" : list));
  }
  openvdb::GridBase::Ptr base = readGridNamed(f, file, name);
  auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
  bool fromFile = bool(grid);
  if (auto dbl = openvdb::gridPtrCast<openvdb::DoubleGrid>(base)) {
    // Houdini writes double grids when asked to; ember's bricks hold float anyway.
    loadWhole(base, file, name);
    grid = openvdb::FloatGrid::create(std::make_shared<openvdb::FloatTree>(dbl->tree()));  // value-converting copy
    grid->setTransform(dbl->transform().copy());
    grid->setGridClass(dbl->getGridClass());
    grid->setName(dbl->getName());
    warn(fmt::format("{}: grid \"{}\" holds double values: converted to float", file.string(), name));
  }
  if (!grid)
    throw InputError(fmt::format("{}: grid \"{}\" ({}) has type {}, must be a float grid (or double, converted)",
                                 file.string(), name, field, base->valueType()));
  if (grid->getGridClass() == openvdb::GRID_LEVEL_SET) {
    if (levelSet != LevelSetMode::Fog)
      throw InputError(fmt::format("{}: grid \"{}\" ({}) is a level set (signed distance, negative inside), not a density; "
                                   "set volume.level_set to \"fog\" to render its inside as density 1",
                                   file.string(), name, field));
    const float halfWidth = float(grid->background() / grid->voxelSize()[0]);
    loadWhole(grid, file, name);
    openvdb::tools::sdfToFogVolume(*grid);
    fromFile = false;
    warn(fmt::format("{}: level set \"{}\" converted to fog (volume.level_set \"fog\"): 1 inside, 0 outside, "
                     "a ramp over the inner {:.3g} voxels of its narrow band",
                     file.string(), name, halfWidth));
  }
  if (!grid->transform().isLinear())
    throw InputError(fmt::format("{}: grid \"{}\" has a non-linear (frustum) transform, which ember does not support",
                                 file.string(), name));
  placeVoxels(*grid, placement);
  return {grid, name, fromFile};
}

// The grid of `c` again from the file, none of its leaves read yet: after a pass
// that dropped them (grids ember made stay as they are).
void rereadFromFile(openvdb::io::File& f, const std::filesystem::path& file, Channel& c, double placement) {
  if (!c.grid || !c.fromFile) return;
  openvdb::GridBase::Ptr base = readGridNamed(f, file, c.name);
  c.grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
  if (!c.grid) throw InputError(fmt::format("{}: grid \"{}\" changed while it loaded", file.string(), c.name));
  placeVoxels(*c.grid, placement);
}

// Whether two grids share one index space: their index-to-world matrices agree
// to a millionth of a voxel, wherever in the world the grids lie (a relative
// test; OpenVDB's == is absolute).
bool sameIndexSpace(const openvdb::FloatGrid& a, const openvdb::FloatGrid& b) {
  const openvdb::Mat4d ma = a.transform().baseMap()->getAffineMap()->getMat4();
  const openvdb::Mat4d mb = b.transform().baseMap()->getAffineMap()->getMat4();
  const double tolerance = 1e-6 * std::min(a.voxelSize()[0], std::min(a.voxelSize()[1], a.voxelSize()[2]));
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (std::abs(ma(i, j) - mb(i, j)) > tolerance) return false;
  return true;
}

// Values of one grid over the 512 voxels of brick `b` (x fastest), or a
// constant. Inactive voxels read as `background` inside the active bounds
// `bounds` and 0 outside them, whatever the file stores there. Through a
// thread's accessor, which keeps the path to the last leaf: the next brick of
// a row is usually under the same internal node.
bool fetchBrick(const openvdb::FloatGrid::ConstAccessor& acc, const openvdb::Coord& origin, const openvdb::CoordBBox& bounds,
                float background, std::vector<float>& out, float& constant) {
  const auto* leaf = acc.probeConstLeaf(origin);
  const openvdb::CoordBBox brick(origin, origin.offsetBy(7));
  const bool inside = bounds.isInside(brick);
  if (!leaf) {
    // A tile or the background: constant over the brick where it lies inside the bounds.
    const bool active = acc.isValueOn(origin);
    const float v = active ? acc.getValue(origin) : background;
    if (inside || v == 0.0f) {
      constant = v;
      return false;
    }
  }
  out.resize(512);
  // OpenVDB leaf offset = x << 6 | y << 3 | z; bricks are x-fastest.
  for (int x = 0; x < 8; ++x)
    for (int y = 0; y < 8; ++y)
      for (int z = 0; z < 8; ++z) {
        const openvdb::Coord c = origin.offsetBy(x, y, z);
        const unsigned o = unsigned(x << 6 | y << 3 | z);
        const bool on = leaf ? leaf->isValueOn(o) : acc.isValueOn(origin);
        float v = on ? (leaf ? leaf->getValue(o) : acc.getValue(origin)) : background;
        if (!on && !bounds.isInside(c)) v = 0.0f;
        out[size_t(x + 8 * (y + 8 * z))] = v;
      }
  return true;
}

// What a grid's values hold where ember reads them: active voxels and tiles
// (each tile voxel counted), and the background that inactive voxels inside the
// active bounds read.
struct ValueCheck {
  uint64_t nonFinite = 0, negative = 0;
  float mostNegative = 0.0f, max = 0.0f;  // max: at least 0
  float largest = -std::numeric_limits<float>::infinity();  // of the finite values (-inf: none)
  void add(float v, uint64_t n) {
    if (!std::isfinite(v)) {
      nonFinite += n;
      return;
    }
    if (v < 0.0f) negative += n, mostNegative = std::min(mostNegative, v);
    max = std::max(max, v);
    largest = std::max(largest, v);
  }
  void join(const ValueCheck& o) {
    nonFinite += o.nonFinite;
    negative += o.negative;
    mostNegative = std::min(mostNegative, o.mostNegative);
    max = std::max(max, o.max);
    largest = std::max(largest, o.largest);
  }
};

// The origins of a grid's leaves by brick layer (origin z / 8, ascending):
// leaves and bricks share their 8^3 alignment, so layer z holds what slab z
// reads. Topology only: no leaf's voxels are read.
std::map<int, std::vector<openvdb::Coord>> leafLayers(const openvdb::FloatGrid& grid) {
  std::map<int, std::vector<openvdb::Coord>> layers;
  for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) layers[leaf->origin().z() >> 3].push_back(leaf->origin());
  return layers;
}

// Drops the leaves at `origins` for inactive background tiles: a leaf's voxels,
// once read, stay in memory otherwise. Not safe beside readers of the tree.
void dropLeaves(openvdb::FloatGrid& grid, const std::vector<openvdb::Coord>& origins) {
  for (const openvdb::Coord& o : origins) grid.tree().addTile(1, o, grid.background(), false);
  grid.tree().clearAllAccessors();
}

// Checks every value a grid holds, layer of leaves by layer (each in parallel).
// With `dropAsRead` each layer's leaves are dropped once checked, so a grid read
// on demand from its file never holds more than one layer of voxels here (it is
// read again for the bricks).
ValueCheck checkValues(openvdb::FloatGrid& grid, const openvdb::CoordBBox& bounds, bool dropAsRead) {
  using Tree = openvdb::FloatTree;
  ValueCheck c;
  // Tiles and the count first: dropped leaves become inactive tiles.
  Tree::ValueOnCIter tiles = grid.tree().cbeginValueOn();
  tiles.setMaxDepth(Tree::ValueOnCIter::LEAF_DEPTH - 1);
  for (; tiles; ++tiles) c.add(*tiles, tiles.getVoxelCount());
  if (!bounds.empty() && grid.activeVoxelCount() < bounds.volume()) c.add(grid.background(), 1);
  for (const auto& [z, origins] : leafLayers(grid)) {
    const Tree& tree = grid.tree();
    c.join(tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, origins.size()), ValueCheck{},
        [&](const tbb::blocked_range<size_t>& r, ValueCheck acc) {
          for (size_t i = r.begin(); i != r.end(); ++i)
            for (auto v = tree.probeConstLeaf(origins[i])->cbeginValueOn(); v; ++v) acc.add(*v, 1);
          return acc;
        },
        [](ValueCheck a, const ValueCheck& b) {
          a.join(b);
          return a;
        }));
    if (dropAsRead) dropLeaves(grid, origins);
  }
  return c;
}

// The relative error of baking a blackbody law per voxel where the tool applies it to the
// interpolated temperature (Cycles): at the centre of each cell the law of the mean of
// its 8 corner temperatures against the mean of the law at the corners (what trilinear
// k_e gives there), in luminance, summed over the cells at active voxels and divided by
// the first's sum. At most about 4M cells are visited (every k-th leaf). Second order:
// refining the lattice k times divides it by about k^2.
double perVoxelMappingError(const openvdb::FloatGrid& t, const std::function<double(float)>& law) {
  using Tree = openvdb::FloatTree;
  openvdb::tree::LeafManager<const Tree> leaves(t.tree());
  const size_t count = leaves.leafCount();
  if (count == 0) return 0.0;
  const size_t stride = std::max<size_t>(1, count / 8192);
  struct Sums {
    double diff = 0, total = 0;
  };
  const Sums sums = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, (count + stride - 1) / stride), Sums{},
      [&](const tbb::blocked_range<size_t>& r, Sums acc) {
        auto a = t.getConstAccessor();
        for (size_t k = r.begin(); k != r.end(); ++k)
          for (auto v = leaves.leaf(k * stride).cbeginValueOn(); v; ++v) {
            const openvdb::Coord c = v.getCoord();
            double meanT = 0, meanLaw = 0;
            for (int i = 0; i < 8; ++i) {
              const float g = a.getValue(c.offsetBy(i & 1, (i >> 1) & 1, (i >> 2) & 1));
              meanT += g / 8.0;
              meanLaw += law(g) / 8.0;
            }
            const double exact = law(float(meanT));
            acc.diff += std::fabs(exact - meanLaw);
            acc.total += std::fabs(exact);
          }
        return acc;
      },
      [](Sums x, const Sums& y) {
        x.diff += y.diff;
        x.total += y.total;
        return x;
      });
  return sums.total > 0 ? sums.diff / sums.total : 0.0;
}

// The refinement "auto" picks: the least k whose predicted error (err / k^2) is at most
// this, and whose refined voxels stay under the cap (beyond it a big volume is
// left as it is, with a warning: it has fine voxels already, and 8x them would not fit).
constexpr double kRefinedMappingErrorTarget = 0.005;  // 16x16 block RMS against Cycles measured about 2x it
constexpr uint64_t kRefineVoxelCap = uint64_t(256) << 20;

}  // namespace

std::vector<GridSummary> listVdbGrids(const std::filesystem::path& file) {
  auto f = openFile(file);
  std::vector<GridSummary> out;
  openvdb::GridPtrVecPtr grids;
  try {
    ReadMemoryCap cap(file);
    grids = f.getGrids();
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: grids cannot be read ({})", file.string(), readFailure(e)));
  }
  // The names a scene must use: OpenVDB tells duplicates apart as "name[1]", ...
  std::vector<std::string> names;
  for (auto it = f.beginName(); it != f.endName(); ++it) names.push_back(it.gridName());
  for (size_t i = 0; i < grids->size(); ++i) {
    const auto& g = (*grids)[i];
    GridSummary s;
    s.name = names.size() == grids->size() ? names[i] : g->getName();
    s.type = g->valueType();
    s.gridClass = openvdb::GridBase::gridClassToString(g->getGridClass());
    auto bb = g->evalActiveVoxelBoundingBox();
    s.empty = bb.empty();
    if (!s.empty) {
      s.voxelMin = {bb.min().x(), bb.min().y(), bb.min().z()};
      s.voxelMax = {bb.max().x(), bb.max().y(), bb.max().z()};
    }
    s.activeVoxels = g->activeVoxelCount();
    s.voxelSize = g->voxelSize()[0];
    s.leafNodes = g->baseTree().leafCount();
    out.push_back(s);
  }
  return out;
}

static VolumeField loadVolumeFieldOf(const VolumeSpec& spec, FieldReads reads, const std::function<void(const std::string&)>& warn);

// Names and value types from the file's header (no voxels are read).
static std::vector<GridNameType> gridNamesAndTypes(const std::filesystem::path& file) {
  auto f = openFile(file);
  openvdb::GridPtrVecPtr grids;
  try {
    ReadMemoryCap cap(file);
    grids = f.readAllGridMetadata();
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: grids cannot be read ({})", file.string(), readFailure(e)));
  }
  std::vector<std::string> names;  // "density[1]" for duplicates, as a scene names them
  for (auto it = f.beginName(); it != f.endName(); ++it) names.push_back(it.gridName());
  std::vector<GridNameType> out;
  for (size_t i = 0; i < grids->size(); ++i)
    out.push_back({names.size() == grids->size() ? names[i] : (*grids)[i]->getName(), (*grids)[i]->valueType()});
  return out;
}

std::vector<std::string> resolveGridNames(VolumeSpec& spec) {
  if (!spec.densityGrid.empty() && spec.emission.mode != EmissionMode::Auto) return {};
  try {
    return chooseGrids(spec, gridNamesAndTypes(spec.file), spec.file.string());
  } catch (const InputError& e) {
    if (spec.sceneFile.empty()) throw;
    throw InputError(fmt::format("{}: volume.file: {}", spec.sceneFile.string(), e.what()));
  }
}

VolumeField loadVolumeField(const VolumeSpec& given, const std::function<void(const std::string&)>& warn, FieldReads reads) {
  VolumeSpec spec = given;
  resolveGridNames(spec);
  try {
    return loadVolumeFieldOf(spec, reads, warn);
  } catch (const InputError& e) {
    if (spec.sceneFile.empty()) throw;
    throw InputError(fmt::format("{}: volume.file: {}", spec.sceneFile.string(), e.what()));
  }
}

std::string explainNoEmission(const VolumeSpec& spec, const VolumeField& field) {
  const EmissionSpec& em = spec.emission;
  if (em.mode != EmissionMode::Blackbody || field.empty()) return "";
  const float kelvin = temperatureKelvin(em, field.temperatureMax);
  std::string s = fmt::format("temperature grid \"{}\" reaches at most {:.4g}, which maps to {:.4g} K (temperature_scale {:g}, "
                              "temperature_offset {:g}{})",
                              em.grid, field.temperatureMax, kelvin, em.temperatureScale, em.temperatureOffset,
                              em.temperatureCutoff > 0 ? fmt::format(", temperature_cutoff {:g} K", em.temperatureCutoff) : "");
  if (field.temperatureMax > 0.0f && field.temperatureMax < 50.0f)
    s += "; a relative grid (Blender's fluid temperature runs about 0..2) needs volume.emission.convention \"blender\" "
         "(kelvin = 1000 x grid) or a temperature_scale";
  return s;
}

float temperatureKelvin(const EmissionSpec& em, float grid) {
  return em.temperatureMapping == TemperatureMapping::OffsetThenScale ? (grid - em.temperatureOffset) * em.temperatureScale
                                                                       : grid * em.temperatureScale + em.temperatureOffset;
}

namespace {

// The law's luminance against the grid value, from a table at 1 K steps up to
// `hottest` K (pbrt's law integrates a spectrum: too slow for 9 evaluations a
// cell), linearly interpolated.
std::function<double(float)> lawLuminance(const EmissionSpec& em, float hottest) {
  std::vector<double> lum(size_t(std::min(1e6f, std::ceil(hottest))) + 2);
  for (size_t k = 0; k < lum.size(); ++k) {
    const double kelvin = double(k);
    const glm::dvec3 e = kelvin < em.temperatureCutoff ? glm::dvec3(0.0)
                         : em.law == BlackbodyLaw::Cycles
                             ? cyclesBlackbodyEmission(kelvin, em.blackbodyIntensity, glm::dvec3(em.tint))
                             : pbrtBlackbodyRgb(kelvin);
    lum[k] = 0.2126 * e.x + 0.7152 * e.y + 0.0722 * e.z;
  }
  return [em, lum = std::move(lum)](float g) {
    const double k = std::clamp(double(temperatureKelvin(em, g)), 0.0, double(lum.size() - 2));
    const size_t i = size_t(k);
    return lum[i] + (k - double(i)) * (lum[i + 1] - lum[i]);
  };
}

// Cycles' law applies to the interpolated temperature; ember bakes k_e per voxel.
// Refining the lattice first (trilinear refinement reproduces sigma_t's and the
// temperature's fields exactly) makes the baked law converge to Cycles' at 1/k^2.
// Sets the field's refinement and errors, and refines both grids (in memory).
void refineForTheLaw(const VolumeSpec& spec, float hottestKelvin, Channel& density, Channel& emission, VolumeField& field,
                     const std::function<void(const std::string&)>& warn) {
  field.mappingError = perVoxelMappingError(*emission.grid, lawLuminance(spec.emission, hottestKelvin));
  int k = spec.temperatureRefine;
  const uint64_t voxels = std::max(density.grid->activeVoxelCount(), emission.grid->activeVoxelCount());
  if (k == 0) {
    k = 1;
    while (k < 4 && field.mappingError / double(k * k) > kRefinedMappingErrorTarget) ++k;
    if (k > 1 && voxels * uint64_t(k * k * k) > kRefineVoxelCap) {
      warn(fmt::format("{}: baking the blackbody per voxel differs from the law of the interpolated temperature "
                       "by an estimated {:.2g}%; refining {}x would take {} voxels, so the VDB's voxels are used "
                       "(volume.temperature_refine sets it)",
                       spec.file.string(), 100 * field.mappingError, k, voxels * uint64_t(k * k * k)));
      k = 1;
    }
  }
  field.temperatureRefine = k;
  field.refinedMappingError = field.mappingError / double(k * k);
  if (k > 1) {
    auto fine = density.grid->transform().copy();
    fine->preScale(1.0 / double(k));
    density = {resampleOntoIndexSpace(*density.grid, *fine, spec.filter), density.name, false};
    emission = {resampleOntoIndexSpace(*emission.grid, *fine, spec.filter), emission.name, false};
  }
}

// The blackbody table at 1 K steps up to `kelvinMax`, in the law's units:
// Cycles' and pbrt's as they emit, ember's normalised so that reference_kelvin
// has luminance 1.
std::vector<glm::vec3> blackbodyTable(const EmissionSpec& em, float kelvinMax) {
  std::vector<glm::vec3> table(size_t(std::ceil(kelvinMax)) + 2);
  if (em.law == BlackbodyLaw::Cycles) {
    for (size_t k = 0; k < table.size(); ++k)
      table[k] = glm::vec3(cyclesBlackbodyEmission(double(k), em.blackbodyIntensity, glm::dvec3(em.tint)));
  } else if (em.law == BlackbodyLaw::Pbrt) {
    for (size_t k = 0; k < table.size(); ++k) table[k] = glm::vec3(pbrtBlackbodyRgb(double(k)));
  } else {
    const double norm = 1.0 / blackbodyLuminance(em.referenceKelvin);
    for (size_t k = 0; k < table.size(); ++k) table[k] = blackbodyRgb(double(k)) * float(norm);
  }
  return table;
}

// The checks of every value of both grids, before any brick is built, so the
// slabs only map values: no error can surface halfway through a build. Grids
// read from the file drop their leaves as they are checked (read again after).
struct GridChecks {
  ValueCheck density, emission;
};
GridChecks checkGrids(const std::filesystem::path& file, Channel& density, Channel& emission,
                      const openvdb::CoordBBox& densityBounds, const openvdb::CoordBBox& emissionBounds) {
  GridChecks c;
  for (auto [ch, bounds, out] : {std::tuple{&density, densityBounds, &c.density}, std::tuple{&emission, emissionBounds, &c.emission}}) {
    if (!ch->grid) continue;
    readingLeaves(ch->grid, file, ch->name, [&] { *out = checkValues(*ch->grid, bounds, ch->fromFile); });
  }
  if (c.density.nonFinite || c.emission.nonFinite)
    throw InputError(fmt::format("{}: grid \"{}\" holds {} NaN or infinite voxel values", file.string(),
                                 c.density.nonFinite ? density.name : emission.name,
                                 c.density.nonFinite ? c.density.nonFinite : c.emission.nonFinite));
  return c;
}

// floor(v / 8): the brick holding voxel coordinate v.
int floorDiv8(int v) { return v >= 0 ? v / 8 : -((-v + 7) / 8); }

// At most this many bricks store a block: one mask voxel per brick with a leaf
// or an active tile, dilated by one brick (a block reads its neighbours), and a
// non-zero background's bricks along the faces of its grid's active bounds.
uint64_t storedBrickBound(const Channel& density, const Channel& emission, const openvdb::CoordBBox& densityBounds,
                          const openvdb::CoordBBox& emissionBounds) {
  openvdb::MaskTree bricks;
  for (const Channel* c : {&density, &emission}) {
    if (!c->grid) continue;
    for (auto leaf = c->grid->tree().cbeginLeaf(); leaf; ++leaf) bricks.setValueOn(leaf->origin() >> 3);
    openvdb::FloatTree::ValueOnCIter tiles = c->grid->tree().cbeginValueOn();
    tiles.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
    for (; tiles; ++tiles) {
      openvdb::CoordBBox b = tiles.getBoundingBox();
      bricks.fill(openvdb::CoordBBox(b.min() >> 3, b.max() >> 3), true, true);
    }
  }
  openvdb::tools::dilateActiveValues(bricks, 1, openvdb::tools::NN_FACE_EDGE_VERTEX, openvdb::tools::EXPAND_TILES);
  uint64_t bound = bricks.activeVoxelCount();
  // A non-zero background is read inside the grid's active bounds and 0 outside
  // them: every brick whose block (one voxel of apron) straddles a face of those
  // bounds stores voxels too, at most two bricks deep per face. Counted as the
  // bounds' bricks grown by one minus those shrunk by one (an upper bound; a
  // brick also in the mask is counted twice). Without it a 0.5 background over a
  // 416^3 box estimated 128 blocks where 32,480 were stored.
  for (const auto& [c, bounds] : {std::pair{&density, densityBounds}, std::pair{&emission, emissionBounds}}) {
    if (!c->grid || c->grid->background() == 0.0f || bounds.empty()) continue;
    uint64_t grown = 1, shrunk = 1;
    for (int a = 0; a < 3; ++a) {
      const int64_t m = int64_t(floorDiv8(bounds.max()[a])) - int64_t(floorDiv8(bounds.min()[a])) + 1;
      grown *= uint64_t(m + 2);
      shrunk *= uint64_t(std::max<int64_t>(m - 2, 0));
    }
    bound += grown - shrunk;
  }
  return bound;
}

// What the slabs map voxels from: the grids and the scene's channel mapping.
struct SlabSource {
  openvdb::FloatGrid::Ptr density, emission;
  bool dropDensity = false, dropEmission = false;  // their leaves dropped as slabs are produced
  openvdb::CoordBBox densityBounds, emissionBounds;
  float sigmaTScale;
  glm::vec3 albedo;
  EmissionSpec em;
  std::vector<glm::vec3> bbTable;
  float kelvinMax;
  std::mutex streaming;  // a field read once serialises its slabs
  int nextSlab = std::numeric_limits<int>::min();

  // (sigma_t, k_e) of one voxel from the grids' values.
  glm::vec4 channels(float d, float e) const {
    const float sigmaT = std::max(d, 0.0f) * sigmaTScale;
    glm::vec3 ke(0.0f);
    if (em.mode == EmissionMode::Grid) ke = std::max(e, 0.0f) * em.scale * em.color;
    if (em.mode == EmissionMode::Blackbody) {
      const float k = std::clamp(temperatureKelvin(em, e), 0.0f, kelvinMax);
      if (k >= em.temperatureCutoff) {
        const size_t i = size_t(k);
        const float fr = k - float(i);
        ke = em.scale * ((1.0f - fr) * bbTable[i] + fr * bbTable[std::min(i + 1, bbTable.size() - 1)]);
      }
    }
    if (em.weighting == EmissionWeighting::Absorption) ke *= sigmaT * (1.0f - albedo);  // k_e = sigma_a Le
    return glm::vec4(sigmaT, ke);
  }

  // Slab bz's non-zero bricks, brick row by brick row in parallel: the grids are
  // only read, which OpenVDB allows from many threads.
  void produce(int bz, glm::ivec3 bmin, glm::ivec3 bmax, BrickSlab& out) const {
    std::vector<BrickSlab> rows(size_t(bmax.y - bmin.y + 1));
    tbb::parallel_for(tbb::blocked_range<int>(bmin.y, bmax.y + 1), [&](const tbb::blocked_range<int>& r) {
      std::vector<float> dv, ev;
      const openvdb::FloatGrid::ConstAccessor da = density->getConstAccessor();
      const openvdb::FloatGrid::ConstAccessor ea = (emission ? emission : density)->getConstAccessor();
      for (int by = r.begin(); by != r.end(); ++by)
        for (int bx = bmin.x; bx <= bmax.x; ++bx) {
          openvdb::Coord origin(bx * 8, by * 8, bz * 8);
          float dc = 0.0f, ec = 0.0f;
          bool dLeaf = fetchBrick(da, origin, densityBounds, density->background(), dv, dc);
          bool eLeaf = emission ? fetchBrick(ea, origin, emissionBounds, emission->background(), ev, ec) : false;
          SourceBrick b;
          if (!dLeaf && !eLeaf) {
            b.constant = true;
            b.value = channels(dc, ec);
            if (b.value == glm::vec4(0.0f)) continue;
          } else {
            b.voxels.resize(512);
            bool any = false;
            for (size_t i = 0; i < 512; ++i) {
              b.voxels[i] = channels(dLeaf ? dv[i] : dc, eLeaf ? ev[i] : ec);
              any = any || b.voxels[i] != glm::vec4(0.0f);
            }
            if (!any) continue;
          }
          rows[size_t(by - bmin.y)].emplace_back(glm::ivec3(bx, by, bz), std::move(b));
        }
    });
    out.clear();
    for (auto& row : rows)
      for (auto& b : row) out.push_back(std::move(b));
  }

  // Drops layer bz's leaves (what slab bz read) from the grids read from the file.
  void dropLayer(int bz, glm::ivec3 bmin, glm::ivec3 bmax) {
    for (auto [grid, drop] : {std::pair{density.get(), dropDensity}, std::pair{emission.get(), dropEmission}}) {
      if (!grid || !drop) continue;
      std::vector<openvdb::Coord> origins;
      for (int by = bmin.y; by <= bmax.y; ++by)
        for (int bx = bmin.x; bx <= bmax.x; ++bx)
          if (grid->tree().probeConstLeaf(openvdb::Coord(bx * 8, by * 8, bz * 8)))
            origins.emplace_back(bx * 8, by * 8, bz * 8);
      dropLeaves(*grid, origins);
    }
  }
};

}  // namespace

static VolumeField loadVolumeFieldOf(const VolumeSpec& spec, FieldReads reads, const std::function<void(const std::string&)>& warn) {
  const std::filesystem::path& file = spec.file;
  auto f = openFile(file);
  VolumeField field;
  for (auto it = f.beginName(); it != f.endName(); ++it) field.gridNames.push_back(it.gridName());
  field.fileBytes = std::filesystem::file_size(file);

  Channel density = readFloatGrid(f, file, spec.densityGrid, "volume.density_grid", spec.levelSet, spec.voxelPlacement, warn);
  Channel emission;
  const EmissionSpec& em = spec.emission;
  if (em.mode != EmissionMode::None)
    emission = readFloatGrid(f, file, em.grid,
                             em.mode == EmissionMode::Grid ? "volume.emission.grid" : "volume.emission.temperature_grid",
                             spec.levelSet, spec.voxelPlacement, warn);

  // A background is the value of every inactive voxel; ember reads it inside
  // the grid's active bounds only (outside them space is empty, not filled).
  for (const Channel* c : {&density, &emission})
    if (c->grid && c->grid->background() != 0.0f)
      warn(fmt::format("{}: grid \"{}\" has background {:g}: its inactive voxels read as {:g} inside its active bounds "
                       "and 0 outside them",
                       file.string(), c->name, c->grid->background(), c->grid->background()));
  auto activeBounds = [](const Channel& c) { return c.grid ? c.grid->evalActiveVoxelBoundingBox() : openvdb::CoordBBox(); };
  // Each a walk of the topology: taken once for the checks, again after any refinement.
  const openvdb::CoordBBox fileDensityBounds = activeBounds(density), fileEmissionBounds = activeBounds(emission);
  if (fileDensityBounds.empty() && fileEmissionBounds.empty()) {
    // The first frames of a simulation are empty: render them black rather than stop a sequence.
    warn(fmt::format("{}: grid \"{}\" has no active voxels: the volume is empty and renders black (or the environment)",
                     file.string(), density.name));
    return field;
  }

  const GridChecks checks = checkGrids(file, density, emission, fileDensityBounds, fileEmissionBounds);
  rereadFromFile(f, file, density, spec.voxelPlacement);
  rereadFromFile(f, file, emission, spec.voxelPlacement);
  if (emission.grid && !sameIndexSpace(*emission.grid, *density.grid)) {
    // Tools write temperature or emission at another resolution, offset or
    // orientation than density: sample its own field at the density grid's voxels.
    const double ev = emission.grid->voxelSize()[0], dv = density.grid->voxelSize()[0];
    auto resampled = resampleOntoIndexSpace(*emission.grid, density.grid->transform(), spec.filter);
    warn(fmt::format("{}: grid \"{}\" (voxel {:.4g}) is in another index space than grid \"{}\" (voxel {:.4g}): its {} "
                     "field is sampled at \"{}\"'s voxels",
                     file.string(), emission.name, ev, density.name, dv,
                     spec.filter == EMBER_FILTER_NEAREST ? "nearest-voxel" : "trilinear", density.name));
    emission = {resampled, emission.name, false};
  }
  const float hottest = emission.grid && std::isfinite(checks.emission.largest) ? checks.emission.largest : 0.0f;
  if (em.mode == EmissionMode::Blackbody && lawAfterInterpolation(em.law) && spec.filter == EMBER_FILTER_TRILINEAR &&
      emission.grid->activeVoxelCount() > 0)
    refineForTheLaw(spec, std::max(0.0f, temperatureKelvin(em, hottest)), density, emission, field, warn);

  field.worldFromIndex = glm::dmat4(spec.worldFromVdbWorld) *
                         toGlm(density.grid->transform().baseMap()->getAffineMap()->getMat4());
  // Union of the brick topologies of both grids: every leaf and every non-zero tile.
  field.densityGrid = density.name;
  field.emissionGrid = emission.grid ? emission.name : "";
  const openvdb::CoordBBox densityBounds = activeBounds(density), emissionBounds = activeBounds(emission);
  openvdb::CoordBBox bbox = densityBounds;
  bbox.expand(emissionBounds);
  field.voxelMin = {bbox.min().x(), bbox.min().y(), bbox.min().z()};
  field.voxelMax = {bbox.max().x(), bbox.max().y(), bbox.max().z()};

  std::vector<glm::vec3> bbTable;
  float kelvinMax = 0.0f;
  if (em.mode == EmissionMode::Blackbody) {
    field.temperatureMax = hottest;
    kelvinMax = std::max(0.0f, temperatureKelvin(em, hottest));  // both mappings increase with the grid value
    if (kelvinMax > 1e6f)
      throw InputError(fmt::format("{}: grid \"{}\" reaches {} K (volume.emission.temperature_scale too large?)",
                                   file.string(), emission.name, kelvinMax));
    bbTable = blackbodyTable(em, kelvinMax);
  }
  {
    // The largest sigma_t and k_e after scaling, bounded by products of maxima.
    const double sigmaTMax = double(checks.density.max) * spec.sigmaTScale;
    double keMax = 0.0;
    if (em.mode == EmissionMode::Grid) keMax = double(checks.emission.max) * em.scale * gpu::max_component(em.color);
    for (auto& c : bbTable) keMax = std::max(keMax, double(em.scale) * gpu::max_component(glm::abs(c)));
    if (em.weighting == EmissionWeighting::Absorption) keMax *= sigmaTMax * double(gpu::max_component(glm::vec3(1.0f) - spec.albedo));
    const double limit = std::numeric_limits<float>::max();
    if (!(sigmaTMax <= limit) || !(keMax <= limit))
      throw InputError(fmt::format("{}: voxel values overflow float after scaling (volume.sigma_t_scale or "
                                   "volume.emission.scale too large for the grid's values: sigma_t up to {:.3g}, k_e up to {:.3g})",
                                   file.string(), sigmaTMax, keMax));
  }
  if (checks.density.negative)
    warn(fmt::format("{}: clamped {} negative voxel values of grid \"{}\" to 0 (most negative: {:g})", file.string(),
                     checks.density.negative, density.name, checks.density.mostNegative));
  if (em.mode == EmissionMode::Grid && checks.emission.negative)
    warn(fmt::format("{}: clamped {} negative voxel values of grid \"{}\" to 0", file.string(), checks.emission.negative,
                     emission.name));

  field.storedBrickBound = storedBrickBound(density, emission, densityBounds, emissionBounds);
  field.brickMin = glm::ivec3(floorDiv8(bbox.min().x()), floorDiv8(bbox.min().y()), floorDiv8(bbox.min().z()));
  field.brickMax = glm::ivec3(floorDiv8(bbox.max().x()), floorDiv8(bbox.max().y()), floorDiv8(bbox.max().z()));

  auto src = std::make_shared<SlabSource>();
  src->density = density.grid;
  src->emission = emission.grid;
  src->dropDensity = reads == FieldReads::OnceAscending && density.fromFile;
  src->dropEmission = reads == FieldReads::OnceAscending && emission.fromFile;
  src->densityBounds = densityBounds;
  src->emissionBounds = emissionBounds;
  src->sigmaTScale = spec.sigmaTScale;
  src->albedo = spec.albedo;
  src->em = em;
  src->bbTable = std::move(bbTable);
  src->kelvinMax = kelvinMax;
  const glm::ivec3 bmin = field.brickMin, bmax = field.brickMax;
  if (reads == FieldReads::Repeatable) {
    field.produceSlab = [src, bmin, bmax](int bz, BrickSlab& out) { src->produce(bz, bmin, bmax, out); };
  } else {
    // Each slab once, ascending: a layer's leaves are dropped once its slab is
    // made, so the grids hold their topology and about one layer of voxels.
    field.produceSlab = [src, bmin, bmax](int bz, BrickSlab& out) {
      std::lock_guard<std::mutex> lock(src->streaming);
      if (bz < src->nextSlab)
        throw std::logic_error(fmt::format("slab {} asked of a field read once, after slab {}", bz, src->nextSlab - 1));
      src->nextSlab = bz + 1;
      src->produce(bz, bmin, bmax, out);
      src->dropLayer(bz, bmin, bmax);
    };
  }
  return field;
}

// ---- Velocity grids (volume.motion) ----------------------------------------

namespace {

// The velocity grid(s) of a file: one vec3 grid, or three float components.
struct VelocityGrids {
  std::vector<std::string> names;  // 1 (vec3) or 3 (x, y, z)
  std::string type;
};

bool isVec3Type(const std::string& t) { return t == "vec3s" || t == "vec3d"; }
bool isScalarType(const std::string& t) { return t == "float" || t == "double"; }

// `stem`'s split components as tools write them (vel.x or vel_x), if all three are float grids.
std::optional<VelocityGrids> splitComponents(const std::vector<GridNameType>& grids, const std::string& stem) {
  for (const char sep : {'.', '_'}) {
    VelocityGrids v;
    for (const char axis : {'x', 'y', 'z'}) {
      const std::string want = stem + sep + axis;
      for (auto& g : grids)
        if (g.name == want && isScalarType(g.type)) v.names.push_back(want);
    }
    if (v.names.size() == 3) {
      v.type = "float";
      return v;
    }
  }
  return std::nullopt;
}

std::optional<VelocityGrids> findVelocityGrids(const VolumeSpec& spec, const std::vector<GridNameType>& grids,
                                               std::string& why) {
  const std::string& named = spec.motion.grid;
  if (!named.empty()) {
    for (auto& g : grids)
      if (g.name == named) {
        if (!isVec3Type(g.type))
          throw InputError(fmt::format("{}: grid \"{}\" (volume.motion.velocity_grid) has type {}, must be a vec3 grid "
                                       "(or name the stem of split {}.x/.y/.z float grids)",
                                       spec.file.string(), named, g.type, named));
        why = "named by volume.motion.velocity_grid";
        return VelocityGrids{{named}, g.type};
      }
    if (auto v = splitComponents(grids, named)) {
      why = "named by volume.motion.velocity_grid (split components)";
      return v;
    }
    std::string list;
    for (auto& g : grids) list += (list.empty() ? "\"" : ", \"") + g.name + "\" (" + g.type + ")";
    throw InputError(fmt::format("{}: no vec3 grid \"{}\" nor its split components {}.x/.y/.z or {}_x/_y/_z "
                                 "(volume.motion.velocity_grid; found: {})",
                                 spec.file.string(), named, named, named, list));
  }
  for (const char* stem : {"vel", "velocity", "v"})
    for (auto& g : grids)
      if (g.name == stem && isVec3Type(g.type)) {
        why = fmt::format("by name (\"{}\": Houdini writes vel, Blender velocity)", stem);
        return VelocityGrids{{g.name}, g.type};
      }
  for (const char* stem : {"vel", "velocity", "v"})
    if (auto v = splitComponents(grids, stem)) {
      why = fmt::format("by name (split components of \"{}\")", stem);
      return v;
    }
  return std::nullopt;
}

// Trilinear value of a grid at a VDB world position (0 outside its active voxels: the background, Houdini's 0).
template <class GridT>
auto sampleAtWorld(const GridT& grid, const openvdb::Vec3d& world) {
  return openvdb::tools::BoxSampler::sample(grid.tree(), grid.transform().worldToIndex(world));
}

// A staggered (MAC) vector grid, as Blender's mantaflow cache writes "velocity" (grid
// class staggered): component a of voxel i lies at the centre of its -a face, i - 0.5 e_a;
// OpenVDB's StaggeredBoxSampler interpolates each component from its own faces.
template <class GridT>
auto sampleStaggeredAtWorld(const GridT& grid, const openvdb::Vec3d& world) {
  return openvdb::tools::StaggeredBoxSampler::sample(grid.tree(), grid.transform().worldToIndex(world));
}

}  // namespace

std::optional<VelocitySource> loadVelocitySource(const VolumeSpec& spec, glm::ivec3 originVoxel, int latticeRefine,
                                                 const std::function<void(const std::string&)>& warn) {
  if (spec.motion.grid == "none") return std::nullopt;
  try {
    std::string why;
    const std::optional<VelocityGrids> found = findVelocityGrids(spec, gridNamesAndTypes(spec.file), why);
    if (!found) return std::nullopt;
    auto f = openFile(spec.file);
    // The density grid's index space is the bricks' (local index = VDB index - originVoxel).
    openvdb::GridBase::Ptr density;
    try {
      ReadMemoryCap cap(spec.file);
      density = f.readGridMetadata(spec.densityGrid);
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}: grid \"{}\" cannot be read ({})", spec.file.string(), spec.densityGrid, readFailure(e)));
    }
    placeVoxels(*density, spec.voxelPlacement);
    const openvdb::math::Transform::Ptr xform = density->transform().copy();
    if (latticeRefine > 1) xform->preScale(1.0 / double(latticeRefine));  // the bricks' lattice
    const double perFrame = double(spec.motion.scale) / (spec.motion.perFrame ? 1.0 : double(spec.motion.fps));
    const glm::dvec3 origin(originVoxel);
    // World velocity (per second or frame) at a density index position -> density index units per frame.
    auto toIndex = [xform, perFrame](const openvdb::Vec3d& v) {
      const openvdb::Vec3d i = xform->baseMap()->applyInverseJacobian(v);
      return glm::dvec3(i.x(), i.y(), i.z()) * perFrame;
    };
    VelocitySource src;
    src.why = why;
    src.voxelSize = xform->voxelSize()[0];
    src.unitsPerFrame = spec.motion.perFrame ? 1.0 : 1.0 / double(spec.motion.fps);
    // The grid's world velocity at a VDB world position, by whichever form the file has.
    std::function<openvdb::Vec3d(const openvdb::Vec3d&)> atWorld;
    if (found->names.size() == 1) {
      openvdb::GridBase::Ptr base = readGridNamed(f, spec.file, found->names[0]);
      loadWhole(base, spec.file, found->names[0]);  // sampled anywhere, while cells are built
      placeVoxels(*base, spec.voxelPlacement);
      const bool staggered = base->getGridClass() == openvdb::GRID_STAGGERED;
      src.grids = fmt::format("\"{}\" ({}{})", found->names[0], base->valueType(),
                              staggered ? ", staggered: each component at its face centre" : "");
      if (auto g = openvdb::gridPtrCast<openvdb::Vec3SGrid>(base))
        atWorld = staggered ? std::function<openvdb::Vec3d(const openvdb::Vec3d&)>(
                                  [g](const openvdb::Vec3d& w) { return openvdb::Vec3d(sampleStaggeredAtWorld(*g, w)); })
                            : [g](const openvdb::Vec3d& w) { return openvdb::Vec3d(sampleAtWorld(*g, w)); };
      else if (auto gd = openvdb::gridPtrCast<openvdb::Vec3DGrid>(base))
        atWorld = staggered ? std::function<openvdb::Vec3d(const openvdb::Vec3d&)>(
                                  [gd](const openvdb::Vec3d& w) { return openvdb::Vec3d(sampleStaggeredAtWorld(*gd, w)); })
                            : [gd](const openvdb::Vec3d& w) { return openvdb::Vec3d(sampleAtWorld(*gd, w)); };
      else
        throw InputError(fmt::format("{}: grid \"{}\" has type {}, must be vec3s or vec3d", spec.file.string(),
                                     found->names[0], base->valueType()));
      if (base->getVectorType() == openvdb::VEC_CONTRAVARIANT_RELATIVE ||
          base->getVectorType() == openvdb::VEC_CONTRAVARIANT_ABSOLUTE)
        warn(fmt::format("{}: velocity grid \"{}\" is marked contravariant (index-space vectors); it is read as world "
                         "vectors, as Houdini and Blender write them",
                         spec.file.string(), found->names[0]));
    } else {
      // Components as float grids (double ones converted, as the density's are).
      std::array<openvdb::FloatGrid::Ptr, 3> c;
      for (size_t a = 0; a < 3; ++a) {
        c[a] = readFloatGrid(f, spec.file, found->names[a], "volume.motion.velocity_grid", LevelSetMode::Refuse,
                             spec.voxelPlacement, warn).grid;
        loadWhole(c[a], spec.file, found->names[a]);  // sampled anywhere, while cells are built
      }
      src.grids = fmt::format("\"{}\", \"{}\", \"{}\" (float components)", found->names[0], found->names[1], found->names[2]);
      atWorld = [c](const openvdb::Vec3d& w) {
        return openvdb::Vec3d(sampleAtWorld(*c[0], w), sampleAtWorld(*c[1], w), sampleAtWorld(*c[2], w));
      };
    }
    src.sampler = [atWorld, xform, toIndex, origin](glm::dvec3 p) {
      return toIndex(atWorld(xform->indexToWorld(openvdb::Vec3d(p.x + origin.x, p.y + origin.y, p.z + origin.z))));
    };
    return src;
  } catch (const InputError& e) {
    if (spec.sceneFile.empty()) throw;
    throw InputError(fmt::format("{}: volume.motion: {}", spec.sceneFile.string(), e.what()));
  }
}

}  // namespace ember
