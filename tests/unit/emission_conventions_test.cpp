// Emission conventions (issue 11): how grid values become k_e. Weighting
// "none" (k_e = Le) and "absorption" (k_e = sigma_a Le), and the temperature
// mappings and cutoff of blackbody emission, checked on the voxels the loader
// builds from a box VDB written through OpenVDB.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "volume/emission/blackbody.h"
#include "volume/emission/cie_1931.h"
#include "volume/vdb/procedural.h"
#include "volume/vdb/vdb_loader.h"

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

// Cycles' blackbody colour against Blender 3.4.1 itself: a Blackbody node at each
// temperature on an emission plane, rendered by Cycles (1 spp, Standard view, float
// EXR). The node clamps negative channels to 0; the Principled Volume does not, and
// neither does cyclesBlackbodyColor (nor the volume's emission, below).
TEST(EmissionConventions, CyclesBlackbodyColourMatchesBlender341) {
  struct Row { double kelvin; glm::dvec3 rgb; };
  const Row table[] = {
      {500, {5.4132948, 0, 0}},         {800, {5.4138598, 0, 0}},
      {900, {4.9839611, 0, 0}},         {965, {4.7305822, 5.3578999e-04, 0}},
      {1000, {4.6013618, 0.039040793, 0}}, {1200, {3.9655330, 0.22789624, 0}},
      {1449, {3.3668847, 0.40409759, 0}}, {1500, {3.2643068, 0.43404534, 0}},
      {1902, {2.6375580, 0.61406243, 0}}, {2000, {2.5200951, 0.64685005, 0.020413024}},
      {3000, {1.7708402, 0.84428394, 0.27222291}}, {3315, {1.6318007, 0.87773514, 0.35586745}},
      {5000, {1.2131100, 0.96078050, 0.76221400}}, {6365, {1.0536449, 0.98303807, 1.0141732}},
      {6500, {1.0425507, 0.98405147, 1.0352712}}, {10000, {0.87138242, 0.99492329, 1.4305084}},
      {11999, {0.82699782, 0.99407446, 1.5667883}}, {12000, {0.82629371, 0.99450684, 1.5663069}},
      {15000, {0.82629371, 0.99450684, 1.5663069}},
  };
  for (const Row& r : table) {
    const glm::dvec3 c = glm::max(cyclesBlackbodyColor(r.kelvin), glm::dvec3(0.0));
    for (int k = 0; k < 3; ++k)  // Cycles evaluates in float: a few ulp
      EXPECT_NEAR(c[k], r.rgb[k], 2e-6 * std::max(1.0, r.rgb[k])) << r.kelvin << " K, channel " << k;
  }
  // The fit's negative channels, as the Principled Volume receives them.
  EXPECT_LT(cyclesBlackbodyColor(900).y, 0.0);
  EXPECT_LT(cyclesBlackbodyColor(1500).z, 0.0);
  EXPECT_GT(cyclesBlackbodyColor(2000).z, 0.0);
}

// The Principled Volume's blackbody: tint x 5.670373e-14 / pi x mix(1, T^4, intensity) x colour.
TEST(EmissionConventions, CyclesBlackbodyEmissionIsStefanBoltzmannTimesTheColour) {
  const double sigma = 5.670373e-14 / M_PI;
  const glm::dvec3 c = cyclesBlackbodyColor(1500);
  const glm::dvec3 e = cyclesBlackbodyEmission(1500, 1.0, glm::dvec3(1, 0.5, 2));
  EXPECT_NEAR(e.x, sigma * std::pow(1500.0, 4) * c.x, 1e-12 * e.x);
  EXPECT_NEAR(e.y, sigma * std::pow(1500.0, 4) * c.y * 0.5, 1e-12 * e.y);
  EXPECT_NEAR(e.z, sigma * std::pow(1500.0, 4) * c.z * 2, 1e-12 * std::fabs(e.z));
  EXPECT_LT(e.z, 0.0) << "negative blue kept, as the Principled Volume keeps it";
  // Luminance about 0.0914 at 1500 K (the scale a hand-tuned ember scene needed).
  const glm::dvec3 w = cyclesBlackbodyEmission(1500, 1.0, glm::dvec3(1));
  EXPECT_NEAR(0.2126 * w.x + 0.7152 * w.y + 0.0722 * w.z, 0.0914, 0.0005);
  const glm::dvec3 half = cyclesBlackbodyEmission(1500, 0.5, glm::dvec3(1));
  EXPECT_NEAR(half.x, sigma * (0.5 + 0.5 * std::pow(1500.0, 4)) * c.x, 1e-12 * half.x);
  EXPECT_EQ(cyclesBlackbodyEmission(1500, 0.0, glm::dvec3(1)), glm::dvec3(0.0)) << "intensity 0: no blackbody";
  EXPECT_EQ(cyclesBlackbodyEmission(100, 1.0, glm::dvec3(1)), glm::dvec3(0.0)) << "below Cycles' closure cutoff";
}

// Under volume.convention "blender" a relative temperature grid becomes Cycles' law of 1000 K x the value.
TEST(EmissionConventions, BlenderConventionMapsTheGridThroughCyclesLaw) {
  VolumeSpec spec = boxSpec("blender.vdb", 1.0f, 1.7f);
  spec.emission.mode = EmissionMode::Blackbody;
  spec.emission.law = BlackbodyLaw::Cycles;
  spec.emission.temperatureScale = 1000.0f;
  spec.emission.tint = glm::vec3(1.0f, 0.8f, 1.0f);
  const glm::vec4 v = boxVoxel(spec);
  const glm::dvec3 want = cyclesBlackbodyEmission(1700.0, 1.0, glm::dvec3(1.0, 0.8, 1.0));
  EXPECT_NEAR(v.y, want.x, 1e-5 * want.x);
  EXPECT_NEAR(v.z, want.y, 1e-5 * want.y);
  EXPECT_NEAR(v.w, want.z, 1e-5 * std::fabs(want.z));
  EXPECT_LT(v.w, 0.0f) << "1700 K: Cycles' fit has negative blue";
}

// pbrt-v4's blackbody: the spectrum divided by its own peak (Wien: B(lambda_max, T) grows
// as T^5), so its luminance times T^5 is ember's unnormalised Planck luminance up to one
// constant; and the 100 K cutoff, offset-then-scale mapping and sigma_a weighting of its media.
TEST(EmissionConventions, PbrtBlackbodyIsPeakNormalised) {
  auto y = [](double t) {
    const glm::dvec3 c = pbrtBlackbodyRgb(t);
    return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
  };
  // ember's own law integrates the analytic fit, pbrt's the CIE table: their luminances
  // differ by under 1% (0.9% at 1000 K, 0.2% at 3000 K), the peak normalisation by T^5 exactly.
  const double k = y(1500) * std::pow(1500.0, 5) / blackbodyLuminance(1500);
  for (double t : {1000.0, 2000.0, 3000.0, 6500.0, 10000.0})
    EXPECT_NEAR(y(t) * std::pow(t, 5) / blackbodyLuminance(t), k, 1e-2 * k) << t << " K";
  // Peak 1 and no division by the Y integral (pbrt's film does not divide): the luminance
  // of a normalised spectrum is below that of the constant 1, the Y integral 106.857,
  // and at the temperatures of fire a few percent of it.
  EXPECT_GT(y(6500), 0.3 * 106.856895);
  EXPECT_LT(y(6500), 106.856895);
  EXPECT_LT(y(1500), 0.05 * 106.856895);
  EXPECT_LT(pbrtBlackbodyRgb(1500).z, 0.0) << "negative blue kept, as pbrt's film keeps it";
  EXPECT_EQ(pbrtBlackbodyRgb(0), glm::dvec3(0.0));
}

// The CIE 1931 table pbrt's law integrates against (volume/emission/cie_1931.h), from Debian's colord-data.
TEST(EmissionConventions, Cie1931TableIsReadAndDamageIsNamed) {
  const Cie1931Table& t = cie1931Table();
  ASSERT_EQ(t.xyz.size(), 95u);
  EXPECT_DOUBLE_EQ(t.startNm, 360.0);
  EXPECT_DOUBLE_EQ(t.stepNm, 5.0);
  EXPECT_DOUBLE_EQ(t.at(555.0).y, 1.0);                                   // the CIE's y-bar peak
  EXPECT_NEAR(t.at(557.5).y, 0.5 * (t.at(555.0).y + t.at(560.0).y), 1e-12);  // linear between samples
  EXPECT_EQ(t.at(300.0), glm::dvec3(0.0));
  EXPECT_EQ(t.at(900.0), glm::dvec3(0.0));
  std::ifstream f("/usr/share/colord/cmf/CIE1931-2deg-XYZ.cmf");
  std::stringstream s;
  s << f.rdbuf();
  const std::string good = s.str();
  EXPECT_NO_THROW(parseCie1931Cmf(good, "good.cmf"));
  const std::string truncated = good.substr(0, good.rfind("END_DATA") - 400) + "\nEND_DATA\n";
  const std::string noBands = std::regex_replace(good, std::regex("SPECTRAL_BANDS"), "SPECTRAL_BONDS");
  const std::string scaled = std::regex_replace(good, std::regex("\t1\.0\t"), "\t2.0\t");
  for (const auto& [name, text] : {std::pair<const char*, std::string>{"truncated.cmf", truncated},
                                   {"nobands.cmf", noBands}, {"scaled.cmf", scaled}, {"empty.cmf", ""}}) {
    try {
      parseCie1931Cmf(text, name);
      ADD_FAILURE() << name << " was accepted";
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(name, 0), 0u) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
}
