#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "shared/bindings.h"
#include "shared/sampling.h"
#include "volume/bricks/brick_grid.h"
#include "volume/vdb/procedural.h"
#include "volume/vdb/vdb_loader.h"

using namespace ember;

namespace {

// A sparse, non-negative test field with smooth and discontinuous parts and a
// constant region, on voxels [0, 40)^3 (not a multiple of 8).
VolumeField testField() {
  return makeVolumeField(glm::ivec3(40, 36, 33), [](glm::ivec3 v) {
    glm::vec3 p(v);
    float r = glm::length(p - glm::vec3(20, 18, 16));
    if (r > 15) return glm::vec4(0.0f);
    if (v.x < 8 && v.y < 8 && v.z < 8) return glm::vec4(3.0f, 1.0f, 1.0f, 1.0f);
    float s = 5.0f * (1.0f + std::sin(0.7f * p.x) * std::cos(0.3f * p.y)) + (v.z % 5 == 0 ? 7.0f : 0.0f);
    return glm::vec4(s, 0.1f * s, 0.2f * r, v.x % 3 == 0 ? 4.0f : 0.0f);
  });
}

glm::vec4 sourceVoxel(const VolumeField& f, glm::ivec3 v) {
  glm::ivec3 b(v.x >> 3, v.y >> 3, v.z >> 3);
  const std::optional<SourceBrick> s = f.brick(b);
  if (!s) return glm::vec4(0.0f);
  if (s->constant) return s->value;
  glm::ivec3 l = v & 7;
  return s->voxels[size_t(l.x + 8 * (l.y + 8 * l.z))];
}

// Trilinear value at local index position p of brick `region`'s region, as the
// shader computes it (through that brick's block).
glm::vec4 trilinear(const BrickGrid& g, glm::vec3 p, glm::ivec3 region) {
  glm::vec3 c = glm::floor(p), f = p - c;
  glm::vec4 s(0.0f);
  for (uint32_t k = 0; k < 8; ++k)
    s += gpu::trilinear_weight(f, k) * g.voxelThrough(region, glm::ivec3(c) + glm::ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1));
  return s;
}

class BrickGridStorage : public ::testing::TestWithParam<uint32_t> {};

}  // namespace

TEST_P(BrickGridStorage, DecodeEqualsSourceWithinQuantisationBound) {
  VolumeField f = testField();
  BrickGrid g = buildBrickGrid(f, GetParam());
  double worst = 0;
  for (int z = -2; z < 44; ++z)
    for (int y = -2; y < 40; ++y)
      for (int x = -2; x < 44; ++x) {
        glm::ivec3 v(x, y, z);
        glm::vec4 src = sourceVoxel(f, v), dec = g.voxel(v - g.originVoxel);
        glm::ivec3 t = glm::ivec3(x >> 3, y >> 3, z >> 3) - g.originVoxel / 8;  // brick table coordinate
        bool inTable = glm::all(glm::greaterThanEqual(t, glm::ivec3(0))) &&
                       glm::all(glm::lessThan(t, glm::ivec3(g.info.brick_dims)));
        gpu::BrickHeader h{};
        h.voxel_block = EMBER_BRICK_NO_VOXELS;
        if (inTable) h = g.table.at(t);
        for (int c = 0; c < 4; ++c) {
          // Bound: half a quantisation step (plus float rounding of min + q*step).
          double bound = GetParam() == EMBER_STORAGE_FLOAT || h.voxel_block == EMBER_BRICK_NO_VOXELS
                             ? 0.0
                             : 0.5 * h.value_step[c] + 4e-7 * std::fabs(src[c]) + 1e-7;
          double err = std::fabs(double(dec[c]) - double(src[c]));
          ASSERT_LE(err, bound) << "voxel " << x << "," << y << "," << z << " channel " << c;
          worst = std::max(worst, err);
        }
      }
  EXPECT_NEAR(worst, double(*std::max_element(g.stats.maxQuantisationError.begin(), g.stats.maxQuantisationError.end())),
              1e-6);
  if (GetParam() == EMBER_STORAGE_FLOAT) {
    EXPECT_EQ(worst, 0.0);
  }
}

TEST_P(BrickGridStorage, MajorantBoundsEveryFilteredValue) {
  BrickGrid g = buildBrickGrid(testField(), GetParam());
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  glm::uvec3 d = g.info.brick_dims;
  for (uint32_t bz = 0; bz < d.z; ++bz)
    for (uint32_t by = 0; by < d.y; ++by)
      for (uint32_t bx = 0; bx < d.x; ++bx) {
        const gpu::BrickHeader& h = g.table.at(glm::ivec3(bx, by, bz));
        for (int s = 0; s < 200; ++s) {
          // A point of the brick's region [8b-0.5, 8b+7.5]^3, corners included.
          glm::vec3 t(u(rng), u(rng), u(rng));
          if (s < 8) t = glm::vec3(s & 1, (s >> 1) & 1, (s >> 2) & 1);
          glm::vec3 p = glm::vec3(bx, by, bz) * 8.0f - 0.5f + 8.0f * t;
          const glm::ivec3 region(bx, by, bz);
          glm::vec4 tri = trilinear(g, p, region);
          glm::vec4 near = g.voxelThrough(region, glm::ivec3(glm::floor(p + 0.5f)));
          ASSERT_LE(tri.x, h.sigma_t_majorant) << "brick " << bx << "," << by << "," << bz;
          ASSERT_LE(near.x, h.sigma_t_majorant);
          ASSERT_LE(gpu::max_component(glm::vec3(tri.y, tri.z, tri.w)), h.emission_bound);
          ASSERT_LE(gpu::max_component(glm::vec3(near.y, near.z, near.w)), h.emission_bound);
        }
      }
}

INSTANTIATE_TEST_SUITE_P(AllStorages, BrickGridStorage,
                         ::testing::Values(EMBER_STORAGE_FLOAT, EMBER_STORAGE_U16, EMBER_STORAGE_U8));

TEST(BrickGrid, ConstantAndEmptyBricksHaveNoVoxelStorage) {
  // A 40^3 constant box: a brick is stored when its block (own voxels and
  // apron) is not constant, so the 3^3 bricks whose blocks lie inside the box
  // are constant, the box's outer bricks and the margin around it are stored.
  BrickGrid g = buildBrickGrid(makeVolumeField(glm::ivec3(40), [](glm::ivec3) { return glm::vec4(2, 1, 1, 1); }),
                               EMBER_STORAGE_U8);
  EXPECT_EQ(g.stats.bricksConstant, 27u);
  EXPECT_EQ(g.stats.bricksTotal, 7u * 7u * 7u);
  EXPECT_EQ(g.stats.bricksWithVoxels + g.stats.bricksEmpty, g.stats.bricksTotal - 27u);
  EXPECT_EQ(g.stats.voxelBytes, g.stats.bricksWithVoxels * uint64_t(EMBER_BRICK_APRON_VOXELS) * 4u);
  const gpu::BrickHeader& centre = g.table.at(glm::ivec3(3));
  EXPECT_EQ(centre.voxel_block, EMBER_BRICK_NO_VOXELS);
  EXPECT_EQ(centre.value_min, glm::vec4(2, 1, 1, 1));
  // Two far-apart voxels: bricks between them touch neither and store nothing.
  BrickGrid sparse = buildBrickGrid(
      makeVolumeField(glm::ivec3(64, 8, 8), [](glm::ivec3 v) { return glm::vec4(v.x == 0 || v.x == 63 ? 1.0f : 0.0f); }),
      EMBER_STORAGE_FLOAT);
  EXPECT_GT(sparse.stats.bricksEmpty, 0u);
}

TEST(VdbLoader, BoxRoundTripsThroughOpenVdb) {
  auto dir = std::filesystem::temp_directory_path() / "ember_unit_vdb";
  std::filesystem::create_directories(dir);
  BoxParams p;
  p.size = 12;
  p.voxelSize = 0.5f;
  p.density = 0.75f;
  p.emission = 2.0f;
  writeBoxVdb(dir / "box.vdb", p);
  VolumeSpec spec;
  spec.file = dir / "box.vdb";
  spec.sigmaTScale = 4.0f;
  spec.emission.mode = EmissionMode::Grid;
  spec.emission.grid = "emission";
  spec.emission.color = glm::vec3(1, 0.5, 0.25);
  VolumeField f = loadVolumeField(spec, [](const std::string&) {});
  EXPECT_EQ(f.voxelMin, glm::ivec3(0));
  EXPECT_EQ(f.voxelMax, glm::ivec3(11));
  EXPECT_FLOAT_EQ(f.worldFromIndex[0][0], 0.5f);
  for (glm::ivec3 v : {glm::ivec3(0), glm::ivec3(11), glm::ivec3(5, 7, 3)})
    EXPECT_EQ(sourceVoxel(f, v), glm::vec4(3.0f, 2.0f, 1.0f, 0.5f));
  EXPECT_EQ(sourceVoxel(f, glm::ivec3(12, 0, 0)), glm::vec4(0.0f));
  // Missing grids name the file, the field and the grids found.
  spec.densityGrid = "smoke";
  try {
    loadVolumeField(spec, [](const std::string&) {});
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("box.vdb"), std::string::npos) << m;
    EXPECT_NE(m.find("volume.density_grid"), std::string::npos) << m;
    EXPECT_NE(m.find("\"density\""), std::string::npos) << m;
  }
}

// The refusal's estimate (VolumeField::storedBrickBound, checked before any
// brick is built) bounds the bricks that store voxels, also where a grid's
// non-zero background is read inside its active bounds and 0 outside them, so
// every brick at the bounds' faces stores voxels (issue 31: 54 estimated, 49,168 stored).
TEST(VdbLoader, StoredBrickBoundHoldsWithABackground) {
  openvdb::initialize();
  const auto dir = std::filesystem::temp_directory_path() / "ember_unit_vdb_background";
  std::filesystem::create_directories(dir);
  for (float background : {0.0f, 0.5f}) {
    openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(background);
    g->setName("density");
    auto acc = g->getAccessor();
    for (int origin : {0, 120})  // two 16^3 blobs, far apart: a box of 17^3 bricks between them
      for (int z = 0; z < 16; ++z)
        for (int y = 0; y < 16; ++y)
          for (int x = 0; x < 16; ++x) acc.setValue(openvdb::Coord(origin + x, origin + y, origin + z), 1.0f + 0.25f * float(x % 3));
    const auto path = dir / "background.vdb";
    openvdb::io::File(path.string()).write({g});
    VolumeSpec spec;
    spec.file = path;
    VolumeField f = loadVolumeField(spec, [](const std::string&) {});
    const uint64_t bound = f.storedBrickBound;
    BrickGrid grid = buildBrickGrid(f, EMBER_STORAGE_FLOAT);
    EXPECT_LE(grid.stats.bricksWithVoxels, bound) << "background " << background;
    EXPECT_LE(bound, 2 * grid.stats.bricksWithVoxels + 64) << "a bound, not a blanket; background " << background;
    if (background != 0.0f) EXPECT_GT(grid.stats.bricksWithVoxels, 1000u) << "the faces' bricks store voxels";
  }
}

// A field read once (FieldReads::OnceAscending, as a render's build reads it:
// each layer of the grids' leaves dropped once its slab is made, the values
// checked beforehand on a first reading that drops them too) builds the very
// bricks a repeatable field builds: a density with a background and an active
// tile, a temperature as float (read from the file on demand) and as double
// (converted whole in memory, never dropped). A slab asked again is refused.
TEST(VdbLoader, AFieldReadOnceBuildsTheSameBricks) {
  openvdb::initialize();
  const auto dir = std::filesystem::temp_directory_path() / "ember_unit_vdb_read_once";
  std::filesystem::create_directories(dir);
  for (bool doubleTemperature : {false, true}) {
    openvdb::FloatGrid::Ptr d = openvdb::FloatGrid::create(0.25f);
    d->setName("density");
    openvdb::DoubleGrid::Ptr td = openvdb::DoubleGrid::create(0.0);
    openvdb::FloatGrid::Ptr tf = openvdb::FloatGrid::create(0.0f);
    auto da = d->getAccessor();
    auto tda = td->getAccessor();
    auto tfa = tf->getAccessor();
    for (int z = 0; z < 40; ++z)
      for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 36; ++x) {
          if ((x - 18) * (x - 18) + (y - 15) * (y - 15) + (z - 20) * (z - 20) > 15 * 15) continue;
          const openvdb::Coord c(x, y, z);
          da.setValue(c, 1.0f + 0.5f * std::sin(0.3f * float(x + 2 * y - z)));
          const double kelvin = 900.0 + 40.0 * double((x * 7 + y * 3 + z) % 37);
          tda.setValue(c, kelvin);
          tfa.setValue(c, float(kelvin));
        }
    d->tree().addTile(1, openvdb::Coord(48, 8, 16), 2.0f, true);  // one active 8^3 tile beside the ball
    openvdb::GridBase::Ptr t = doubleTemperature ? openvdb::GridBase::Ptr(td) : openvdb::GridBase::Ptr(tf);
    t->setName("temperature");
    const auto path = dir / "ball.vdb";
    openvdb::io::File(path.string()).write({d, t});
    VolumeSpec spec;
    spec.file = path;
    spec.emission.mode = EmissionMode::Blackbody;
    spec.emission.grid = "temperature";
    const VolumeField repeatable = loadVolumeField(spec, [](const std::string&) {});
    const VolumeField once = loadVolumeField(spec, [](const std::string&) {}, FieldReads::OnceAscending);
    EXPECT_EQ(once.storedBrickBound, repeatable.storedBrickBound);
    EXPECT_EQ(once.temperatureMax, repeatable.temperatureMax);
    EXPECT_FLOAT_EQ(repeatable.temperatureMax, 900.0f + 40.0f * 36.0f);
    const BrickGrid a = buildBrickGrid(repeatable, EMBER_STORAGE_FLOAT);
    const BrickGrid again = buildBrickGrid(repeatable, EMBER_STORAGE_FLOAT);  // repeatable: a second build reads it all again
    const BrickGrid b = buildBrickGrid(once, EMBER_STORAGE_FLOAT);
    EXPECT_GT(a.stats.bricksWithVoxels, 20u);
    EXPECT_EQ(a.contentHash(), again.contentHash()) << "double " << doubleTemperature;
    EXPECT_EQ(a.contentHash(), b.contentHash()) << "double " << doubleTemperature;
    BrickSlab slab;
    EXPECT_THROW(once.slab(once.brickMin.z, slab), std::logic_error) << "a slab of a field read once, asked again";
  }
}

// A leaf whose voxels fail to decode (its compressed data damaged) is found by
// the values' check, which reads the leaves on demand: one InputError naming
// the file, and no crash after it (OpenVDB leaves such a leaf half-loaded, and
// destroying its grid then freed its values as file info: a SEGV found by
// fuzzing). The damage is searched for: runs of zeros over the file until one
// lands in a leaf's compressed chunk.
TEST(VdbLoader, ALeafThatFailsToDecodeIsRefusedCleanly) {
  openvdb::initialize();
  const auto dir = std::filesystem::temp_directory_path() / "ember_unit_vdb_undecodable";
  std::filesystem::create_directories(dir);
  openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(0.0f);
  g->setName("density");
  auto acc = g->getAccessor();
  for (int z = 0; z < 32; ++z)
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) acc.setValue(openvdb::Coord(x, y, z), 1.0f + float((x * 7 + y * 13 + z * 5) % 11));
  const auto good = dir / "good.vdb";
  {
    openvdb::io::File out(good.string());
    out.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
    out.write({g});
  }
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(bytes.size(), 4096u);
  VolumeSpec spec;
  spec.file = dir / "damaged.vdb";
  std::string found;
  for (size_t at = bytes.size() / 4; at + 16 < bytes.size() && found.empty(); at += 37) {
    std::string damaged = bytes;
    std::fill(damaged.begin() + std::ptrdiff_t(at), damaged.begin() + std::ptrdiff_t(at + 16), '\0');
    std::ofstream(spec.file, std::ios::binary) << damaged;
    try {
      (void)loadVolumeField(spec, [](const std::string&) {});
    } catch (const InputError& e) {
      const std::string m = e.what();
      if (m.find("decompress") != std::string::npos) found = m;
    }
  }
  ASSERT_FALSE(found.empty()) << "no run of zeros reached a leaf's compressed data";
  EXPECT_NE(found.find("damaged.vdb: grid \"density\" cannot be read"), std::string::npos) << found;
  EXPECT_EQ(found.find('\n'), std::string::npos) << found;
}
