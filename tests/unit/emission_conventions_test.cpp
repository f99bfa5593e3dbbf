// Emission conventions (issue 11): how grid values become k_e. Weighting
// "none" (k_e = Le) and "absorption" (k_e = sigma_a Le), and the temperature
// mappings and cutoff of blackbody emission, checked on the voxels the loader
// builds from a box VDB written through OpenVDB.
#include <gtest/gtest.h>

#include <filesystem>

#include "volume/blackbody.h"
#include "volume/procedural.h"
#include "volume/vdb_loader.h"

using namespace ember;

namespace {

// The loaded value of the box's voxel (3, 4, 5): (sigma_t, k_e.rgb).
glm::vec4 boxVoxel(const VolumeSpec& spec) {
  VolumeField f = loadVolumeField(spec, [](const std::string&) {});
  const std::optional<SourceBrick> b = f.brick(glm::ivec3(0));
  if (!b) return glm::vec4(0.0f);
  if (b->constant) return b->value;
  return b->voxels[3 + 8 * (4 + 8 * 5)];
}

VolumeSpec boxSpec(const char* name, float density, float emission) {
  auto dir = std::filesystem::temp_directory_path() / "ember_unit_conventions";
  std::filesystem::create_directories(dir);
  BoxParams p;
  p.size = 8;
  p.density = density;
  p.emission = emission;
  writeBoxVdb(dir / name, p);
  VolumeSpec spec;
  spec.file = dir / name;
  spec.sigmaTScale = 4.0f;
  spec.emission.grid = "emission";
  return spec;
}

}  // namespace

TEST(EmissionConventions, WeightingNoneTakesTheGridAsKe) {
  VolumeSpec spec = boxSpec("none.vdb", 0.5f, 3.0f);
  spec.emission.mode = EmissionMode::Grid;
  spec.emission.scale = 2.0f;
  spec.emission.color = glm::vec3(1.0f, 0.5f, 0.25f);
  EXPECT_EQ(boxVoxel(spec), glm::vec4(2.0f, 6.0f, 3.0f, 1.5f));
}

TEST(EmissionConventions, WeightingAbsorptionMultipliesBySigmaA) {
  VolumeSpec spec = boxSpec("absorption.vdb", 0.5f, 3.0f);
  spec.emission.mode = EmissionMode::Grid;
  spec.emission.weighting = EmissionWeighting::Absorption;
  spec.albedo = glm::vec3(0.5f, 0.25f, 0.0f);
  // sigma_t = 0.5 * 4 = 2, sigma_a = 2 (1 - albedo) = (1, 1.5, 2), Le = 3.
  glm::vec4 v = boxVoxel(spec);
  EXPECT_FLOAT_EQ(v.x, 2.0f);
  EXPECT_FLOAT_EQ(v.y, 3.0f);
  EXPECT_FLOAT_EQ(v.z, 4.5f);
  EXPECT_FLOAT_EQ(v.w, 6.0f);
}

TEST(EmissionConventions, TemperatureMappingsAndCutoff) {
  VolumeSpec spec = boxSpec("temperature.vdb", 1.0f, 2.0f);
  spec.emission.mode = EmissionMode::Blackbody;
  spec.emission.referenceKelvin = 1500.0f;
  spec.emission.scale = 3.0f;
  const glm::vec3 at2000 = 3.0f * blackbodyRgb(2000.0) / float(blackbodyLuminance(1500.0));
  auto ke = [&](const VolumeSpec& s) { return glm::vec3(boxVoxel(s).y, boxVoxel(s).z, boxVoxel(s).w); };
  // Relative grid: kelvin = 2 * 500 + 1000.
  spec.emission.temperatureScale = 500.0f;
  spec.emission.temperatureOffset = 1000.0f;
  glm::vec3 a = ke(spec);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], at2000[c], 1e-5f * at2000[c]) << c;
  // pbrt-v4: kelvin = (2 - (-2)) * 500.
  spec.emission.temperatureMapping = TemperatureMapping::OffsetThenScale;
  spec.emission.temperatureOffset = -2.0f;
  glm::vec3 b = ke(spec);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(b[c], at2000[c], 1e-5f * at2000[c]) << c;
  EXPECT_FLOAT_EQ(temperatureKelvin(spec.emission, 2.0f), 2000.0f);
  // Colder than the cutoff: no emission (the cutoff is in Kelvin, after the mapping).
  spec.emission.temperatureCutoff = 2001.0f;
  EXPECT_EQ(ke(spec), glm::vec3(0.0f));
  spec.emission.temperatureCutoff = 1999.0f;
  EXPECT_NE(ke(spec), glm::vec3(0.0f));
}

// Scales that push finite grid values out of float range are refused, naming the fields.
TEST(EmissionConventions, OverflowingScalesAreRefused) {
  VolumeSpec spec = boxSpec("overflow.vdb", 0.5f, 3.0f);
  spec.emission.mode = EmissionMode::Grid;
  spec.emission.weighting = EmissionWeighting::Absorption;
  spec.emission.scale = 1e30f;
  spec.sigmaTScale = 1e12f;  // k_e = sigma_a Le = 5e11 * 3e30
  try {
    boxVoxel(spec);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("overflow.vdb"), std::string::npos) << m;
    EXPECT_NE(m.find("volume.emission.scale"), std::string::npos) << m;
  }
}
