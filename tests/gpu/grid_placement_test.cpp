// Every grid placed by its own world transform (issue 28): a homogeneous cube
// whose emission grid lies in another index space (twice the voxel size over
// the same world bounds, half a voxel off, rotated, far from the index origin),
// and the whole volume under each convention's voxel placement (OpenVDB: voxel i
// at i; Cycles 3.4: at i + 0.5), rendered by the exact integrator (no noise)
// along one ray, against the closed form of the continuous model: each grid's
// own trilinear field in its own (placed) index space, sampled by OpenVDB, the
// emission-absorption integral L = int k_e(s) exp(-int_0^s sigma_t) ds taken by
// a 200000-step midpoint rule in double (error far below 1e-6).
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include "support/gpu_fixture.h"
#include "volume/bricks/brick_grid.h"
#include "volume/vdb/vdb_loader.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

constexpr int kN = 16;
constexpr double kH = 1.0 / kN;
constexpr double kSigmaScale = 2.0;

openvdb::FloatGrid::Ptr filled(const std::string& name, openvdb::Coord lo, openvdb::Coord hi,
                               openvdb::math::Transform::Ptr xform) {
  auto g = openvdb::FloatGrid::create(0.0f);
  g->setName(name);
  g->setGridClass(openvdb::GRID_FOG_VOLUME);
  g->denseFill(openvdb::CoordBBox(lo, hi), 1.0f, true);
  g->setTransform(xform);
  return g;
}

openvdb::math::Transform::Ptr linear(double voxel, openvdb::Vec3d translate) {
  auto t = openvdb::math::Transform::createLinearTransform(voxel);
  t->postTranslate(translate);
  return t;
}

struct Case {
  std::string name;
  openvdb::FloatGrid::Ptr density, emission;
  glm::dvec2 ray{7.5 * kH, 7.5 * kH};  // world x, y of the ray (along -z)
  const char* convention = "openvdb";
};

// A grid's trilinear field at world point w, with its voxels placed at i + placement.
double field(const openvdb::FloatGrid& g, openvdb::Vec3d w, double placement) {
  const openvdb::Vec3d i = g.transform().worldToIndex(w) - openvdb::Vec3d(placement);
  return openvdb::tools::BoxSampler::sample(g.tree(), i);
}

// L along the ray from z = +2 towards -z (the camera's), through both fields.
double closedForm(const Case& c, double placement) {
  const int steps = 200000;
  const double z0 = 2.0, z1 = -1.0, dz = (z0 - z1) / steps;
  double tau = 0.0, L = 0.0;
  for (int k = 0; k < steps; ++k) {
    const openvdb::Vec3d w(c.ray.x, c.ray.y, z0 - (k + 0.5) * dz);
    const double s = kSigmaScale * field(*c.density, w, placement), e = field(*c.emission, w, placement);
    // Exact over a step for constant values: int_0^dz e exp(-tau - s t) dt.
    L += e * std::exp(-tau) * (s > 0 ? -std::expm1(-s * dz) / s : dz);
    tau += s * dz;
  }
  return L;
}

double render(const Case& c, const std::filesystem::path& dir) {
  const auto file = dir / (c.name + ".vdb");
  openvdb::io::File(file.string()).write({c.density, c.emission});
  VolumeSpec spec;
  spec.file = file;
  spec.densityGrid = "density";
  spec.sigmaTScale = float(kSigmaScale);
  spec.emission.mode = EmissionMode::Grid;
  spec.emission.grid = "emission";
  spec.voxelPlacement = std::string(c.convention) == "blender" ? 0.5 : 0.0;
  BrickGrid grid = buildBrickGrid(loadVolumeField(spec, [](const std::string&) {}), EMBER_STORAGE_FLOAT);
  RenderSettings s;
  s.width = s.height = 1;
  s.pixelJitter = false;
  s.camera.position = {float(c.ray.x), float(c.ray.y), 2.0f};
  s.camera.lookAt = {float(c.ray.x), float(c.ray.y), 0.0f};
  s.camera.projection = EMBER_PROJECTION_ORTHOGRAPHIC;
  s.camera.orthoHeight = 1e-3f;
  s.filter = EMBER_FILTER_TRILINEAR;
  s.estimator = EMBER_ESTIMATOR_EXACT;
  Renderer r(test::gpuContext(), grid, s);
  r.renderSamples(0, 1);
  return test::filmMean(r);
}

}  // namespace

TEST_F(GpuTest, GridsInOtherIndexSpacesRenderTheirClosedForms) {
  openvdb::initialize();
  const auto dir = std::filesystem::temp_directory_path() / "ember_gpu_grid_placement";
  std::filesystem::create_directories(dir);
  const openvdb::Coord lo(0), hi(kN - 1);
  auto density = [&] { return filled("density", lo, hi, linear(kH, openvdb::Vec3d(0.0))); };
  std::vector<Case> cases;
  cases.push_back({"same", density(), filled("emission", lo, hi, linear(kH, openvdb::Vec3d(0.0)))});
  // Twice the voxel size over the same world bounds: centres half a density voxel off.
  cases.push_back({"twice", density(), filled("emission", lo, openvdb::Coord(kN / 2 - 1), linear(2 * kH, openvdb::Vec3d(0.5 * kH)))});
  cases.push_back({"offset", density(), filled("emission", lo, hi, linear(kH, openvdb::Vec3d(0.5 * kH)))});
  {
    // A 16 x 8 x 16 emission box turned 90 degrees about x around the cube's centre:
    // its 8 voxels of y now run along z, the ray's axis.
    auto t = openvdb::math::Transform::createLinearTransform(kH);
    t->postTranslate(openvdb::Vec3d(-7.5 * kH, -3.5 * kH, -7.5 * kH));
    t->postRotate(M_PI / 2, openvdb::math::X_AXIS);
    t->postTranslate(openvdb::Vec3d(7.5 * kH));
    cases.push_back({"rotated", density(), filled("emission", lo, openvdb::Coord(kN - 1, 7, kN - 1), t)});
  }
  {
    // Index coordinates near 4e7 (a volume far from its VDB's origin), the same world place.
    const int far = 40000000;
    const openvdb::Coord flo(far), fhi(far + kN - 1);
    cases.push_back({"far", filled("density", flo, fhi, linear(kH, openvdb::Vec3d(-far * kH))),
                     filled("emission", flo, fhi, linear(kH, openvdb::Vec3d(-far * kH + 0.5 * kH)))});
  }
  // Placement: a ray a quarter voxel inside the last voxel centre in x, where the
  // two conventions' fields differ (OpenVDB's ramps down there, Cycles' is still 1).
  for (const char* conv : {"openvdb", "blender"}) {
    Case c{std::string("placement-") + conv, density(), filled("emission", lo, hi, linear(kH, openvdb::Vec3d(0.0)))};
    c.ray = {15.25 * kH, 7.5 * kH};
    c.convention = conv;
    cases.push_back(c);
  }
  for (const Case& c : cases) {
    const double placement = std::string(c.convention) == "blender" ? 0.5 : 0.0;
    const double exact = closedForm(c, placement), got = render(c, dir);
    // The target (issue 28): within 1% of the closed form. What remains is the
    // emission's re-interpolation on the density's lattice (0.09% for "twice").
    EXPECT_NEAR(got, exact, 0.01 * exact) << c.name;
    std::printf("%s: %.6f closed %.6f (%+.4f%%)\n", c.name.c_str(), got, exact, 100 * (got / exact - 1));
    if (c.name.rfind("placement", 0) == 0) {
      // Negative control: the other convention's closed form is far outside that tolerance.
      const double other = closedForm(c, 0.5 - placement);
      EXPECT_GT(std::fabs(got - other), 0.05 * exact) << c.name << ": " << got << " against the other placement's " << other;
    }
  }
}
