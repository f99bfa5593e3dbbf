// Velocity grids placed by their own transforms (issue 28): a staggered (MAC) grid, as
// Blender's mantaflow cache writes "velocity" (each component at the centre of its -axis
// face), a grid at another voxel size and offset, and the blender convention's half-voxel
// placement, all read back as the same linear field v_x = c x (world x in voxels of the
// density grid) at the density's index positions.
#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <filesystem>

#include "volume/vdb/vdb_loader.h"

using namespace ember;

namespace {

constexpr double kH = 1.0 / 16, kC = 0.5;  // v_x = kC x world x / kH (world units per frame)

openvdb::FloatGrid::Ptr density() {
  auto g = openvdb::FloatGrid::create(0.0f);
  g->setName("density");
  g->denseFill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(15)), 1.0f, true);
  g->setTransform(openvdb::math::Transform::createLinearTransform(kH));
  return g;
}

// A vec3 grid holding v_x = kC x (world x) / kH at each component's own position.
openvdb::Vec3SGrid::Ptr velocity(double voxel, double offset, bool staggered) {
  auto g = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
  g->setName("velocity");
  auto t = openvdb::math::Transform::createLinearTransform(voxel);
  t->postTranslate(openvdb::Vec3d(offset));
  g->setTransform(t);
  if (staggered) g->setGridClass(openvdb::GRID_STAGGERED);
  const int n = int(std::lround(1.0 / voxel)) + 4;
  auto a = g->getAccessor();
  for (int i = -4; i < n; ++i)
    for (int j = -4; j < n; ++j)
      for (int k = -4; k < n; ++k) {
        // The x component sits at the voxel's centre, or at its -x face when staggered.
        const double x = t->indexToWorld(openvdb::Vec3d(staggered ? i - 0.5 : i, j, k)).x();
        a.setValue(openvdb::Coord(i, j, k), openvdb::Vec3s(float(kC * x / kH), 0.0f, 0.0f));
      }
  return g;
}

VolumeSpec specFor(const std::string& name, openvdb::GridBase::Ptr vel, double placement) {
  openvdb::initialize();
  const auto dir = std::filesystem::temp_directory_path() / "ember_unit_velocity_source";
  std::filesystem::create_directories(dir);
  const auto file = dir / (name + ".vdb");
  openvdb::io::File(file.string()).write({density(), vel});
  VolumeSpec spec;
  spec.file = file;
  spec.densityGrid = "density";
  spec.motion.perFrame = true;
  spec.voxelPlacement = placement;
  return spec;
}

// x velocity in density index units per frame at local index position p.
double vx(const VolumeSpec& spec, glm::dvec3 p) {
  auto src = loadVelocitySource(spec, glm::ivec3(0), 1, [](const std::string&) {});
  EXPECT_TRUE(src.has_value());
  return src ? src->sampler(p).x : 0.0;
}

}  // namespace

TEST(VelocitySource, StaggeredOffsetAndPlacedGridsReadTheirOwnField) {
  for (const glm::dvec3 p : {glm::dvec3(4.0, 5.0, 6.0), glm::dvec3(7.3, 8.6, 2.2), glm::dvec3(11.75, 3.5, 9.1)}) {
    // The field in density index units per frame at p: world x = p.x kH (openvdb placement),
    // v_x = kC p.x world units per frame = kC p.x / kH index units.
    const double want = kC * p.x / kH;
    EXPECT_NEAR(vx(specFor("centred", velocity(kH, 0.0, false), 0.0), p), want, 1e-4) << p.x;
    EXPECT_NEAR(vx(specFor("staggered", velocity(kH, 0.0, true), 0.0), p), want, 1e-4) << p.x;
    EXPECT_NEAR(vx(specFor("coarse", velocity(2 * kH, 0.5 * kH, true), 0.0), p), want, 1e-4) << p.x;
    // Blender's placement moves every grid by half of its own voxel: the density's index
    // p is at world (p + 0.5) kH, and the velocity grid's samples moved with it.
    EXPECT_NEAR(vx(specFor("placed", velocity(kH, 0.0, true), 0.5), p), want, 1e-4) << p.x;
  }
  // Negative control: the staggered grid read as a centred one is half a voxel off.
  auto g = velocity(kH, 0.0, true);
  g->setGridClass(openvdb::GRID_UNKNOWN);
  EXPECT_NEAR(std::fabs(vx(specFor("misread", g, 0.0), glm::dvec3(4, 5, 6)) - kC * 4 / kH), kC * 0.5 / kH, 1e-3);
}
