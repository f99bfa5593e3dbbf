// Counter-based random numbers: the image depends on the seed only, not on how
// samples are split into submits.
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "support/gpu_fixture.h"
#include "volume/bricks/brick_grid.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

BrickGrid blob() { return test::blobVolume(EMBER_STORAGE_U16); }

RenderSettings settings(uint32_t seed) {
  RenderSettings s;
  s.width = 24;
  s.height = 20;
  s.camera.position = {1.0f, 1.2f, 4.0f};
  s.camera.lookAt = {1.0f, 1.0f, 1.0f};
  s.estimator = EMBER_ESTIMATOR_COMBINED;
  s.seed = seed;
  return s;
}

bool sameFilm(const Renderer& a, const Renderer& b) {
  auto fa = a.film(), fb = b.film();
  return fa.size() == fb.size() && std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(gpu::FilmPixel)) == 0;
}

}  // namespace

TEST_F(GpuTest, SameSeedGivesIdenticalImage) {
  BrickGrid g = blob();
  Renderer a(test::gpuContext(), g, settings(5)), b(test::gpuContext(), g, settings(5)), c(test::gpuContext(), g, settings(6));
  a.renderSamples(0, 8);
  b.renderSamples(0, 8);
  c.renderSamples(0, 8);
  EXPECT_TRUE(sameFilm(a, b));
  EXPECT_FALSE(sameFilm(a, c));
  EXPECT_GT(test::filmMean(a), 0.0);
}

TEST_F(GpuTest, TwoPassesOfEightEqualOnePassOfSixteen) {
  BrickGrid g = blob();
  Renderer one(test::gpuContext(), g, settings(9)), two(test::gpuContext(), g, settings(9));
  one.renderSamples(0, 16);
  two.renderSamples(0, 8);
  two.renderSamples(8, 8);
  EXPECT_TRUE(sameFilm(one, two));
}

// A small film renders several samples of each pixel per wave; the film adds
// them in sample order, so it does not depend on the wave size, even when the
// last wave of a submit is partial (10 = 7 + 3 samples).
TEST_F(GpuTest, FilmDoesNotDependOnSamplesPerWave) {
  BrickGrid g = blob();
  RenderSettings s = settings(4);
  s.albedo = glm::vec3(0.6f);
  s.maxDepth = 5;
  s.technique = EMBER_TECHNIQUE_FNEE;
  s.environment = constantEnvironment(glm::vec3(0.2f));
  s.wavePaths = 1;
  Renderer single(test::gpuContext(), g, s);
  s.wavePaths = 7 * s.width * s.height;
  Renderer seven(test::gpuContext(), g, s);
  s.wavePaths = RenderSettings{}.wavePaths;
  Renderer standard(test::gpuContext(), g, s);
  EXPECT_EQ(single.samplesPerWave(), 1u);
  EXPECT_EQ(seven.samplesPerWave(), 7u);
  EXPECT_GT(standard.samplesPerWave(), 10u);
  for (Renderer* r : {&single, &seven, &standard}) r->renderSamples(0, 10);
  EXPECT_TRUE(sameFilm(single, seven));
  EXPECT_TRUE(sameFilm(single, standard));
  EXPECT_GT(test::filmMean(single), 0.0);
}

// The fused megakernel and the compacted wavefront run the same stages with the
// same random numbers, so they render the same samples as the wavefront passes.
TEST_F(GpuTest, MegakernelAndCompactedRenderTheSameSamplesAsTheWavefront) {
  BrickGrid g = blob();
  for (uint32_t technique : {uint32_t(EMBER_TECHNIQUE_NEE), uint32_t(EMBER_TECHNIQUE_FNEE_CONNECTED)}) {
    RenderSettings s = settings(3);
    s.albedo = glm::vec3(0.7f, 0.8f, 0.9f);
    s.phaseG = 0.3f;
    s.maxDepth = 6;
    s.technique = technique;
    s.environment = constantEnvironment(glm::vec3(0.2f));
    s.compactPaths = false;
    Renderer wave(test::gpuContext(), g, s);
    s.compactPaths = true;
    Renderer compacted(test::gpuContext(), g, s);
    s.compactPaths = false;
    s.megakernel = true;
    Renderer mega(test::gpuContext(), g, s);
    wave.renderSamples(0, 4);
    compacted.renderSamples(0, 4);
    mega.renderSamples(0, 4);
    EXPECT_TRUE(sameFilm(wave, mega)) << "technique " << technique;
    EXPECT_TRUE(sameFilm(wave, compacted)) << "technique " << technique;
  }
}

// Effects specialisation (issue: simulate only the effects a scene calls for):
// a pipeline built without an effect the scene lacks skips exactly the code
// that the general kernel skips at run time, with the same random numbers, so
// the images are identical.
TEST_F(GpuTest, SpecialisedKernelsRenderTheSameSamplesAsTheGeneralKernel) {
  BrickGrid emitting = blob();
  BrickGrid dark = buildBrickGrid(makeVolumeField(glm::ivec3(20), [](glm::ivec3 v) {
    float r = glm::length(glm::vec3(v) - 9.5f);
    return glm::vec4(r < 9 ? 15.0f : 0.0f, 0.0f, 0.0f, 0.0f);
  }, glm::scale(glm::mat4(1.0f), glm::vec3(0.1f))), EMBER_STORAGE_FLOAT);
  struct Case {
    const BrickGrid* grid;
    bool scatter, environment;
    uint32_t technique, expectedEffects;
    const char* name;
  };
  const Case cases[] = {
      {&emitting, false, false, EMBER_TECHNIQUE_PT, EMBER_EFFECT_EMISSION, "emission only"},
      {&emitting, true, false, EMBER_TECHNIQUE_NEE, EMBER_EFFECT_EMISSION | EMBER_EFFECT_SCATTERING, "no environment"},
      {&emitting, true, false, EMBER_TECHNIQUE_FNEE_CONNECTED, EMBER_EFFECT_EMISSION | EMBER_EFFECT_SCATTERING,
       "no environment, fnee-connected"},
      {&dark, true, true, EMBER_TECHNIQUE_FNEE, EMBER_EFFECT_SCATTERING | EMBER_EFFECT_ENVIRONMENT, "no emission"},
      {&emitting, false, true, EMBER_TECHNIQUE_PT, EMBER_EFFECT_EMISSION | EMBER_EFFECT_ENVIRONMENT,
       "no scattering, constant environment (no map)"},
  };
  for (const Case& c : cases) {
    RenderSettings s = settings(11);
    s.technique = c.technique;
    if (c.scatter) {
      s.albedo = glm::vec3(0.8f);
      s.phaseG = 0.2f;
      s.maxDepth = 6;
    }
    if (c.environment) s.environment = constantEnvironment(glm::vec3(0.3f));
    Renderer special(test::gpuContext(), *c.grid, s);
    s.specialise = false;
    Renderer general(test::gpuContext(), *c.grid, s);
    EXPECT_EQ(special.effects(), c.expectedEffects) << c.name;
    EXPECT_EQ(general.effects(), EMBER_EFFECTS_ALL) << c.name;
    special.renderSamples(0, 4);
    general.renderSamples(0, 4);
    EXPECT_GT(test::filmMean(general), 0.0) << c.name;
    EXPECT_TRUE(sameFilm(special, general)) << c.name << ": " << test::filmMean(special) << " vs " << test::filmMean(general);
  }
}
