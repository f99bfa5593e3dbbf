// The render identity (render/render_identity.h): every class of setting that
// changes samples changes it, and the difference names the key; what does not
// change samples leaves it alone.
#include <gtest/gtest.h>

#include <functional>

#include <glm/gtc/matrix_transform.hpp>

#include "render/render_identity.h"
#include "volume/bricks/brick_grid.h"
#include "volume/bricks/volume_field.h"

using namespace ember;

namespace {

struct Inputs {
  RenderSettings settings;
  VolumeSpec volume;
  EnvironmentSpec environment;
  float voxel = 2.0f;  // sigma_t of one voxel of the grid
};

BrickGrid gridOf(const Inputs& in) {
  return buildBrickGrid(makeVolumeField(glm::ivec3(9), [&](glm::ivec3 v) {
    float d = v == glm::ivec3(4) ? in.voxel : 1.0f;
    return glm::vec4(d, 0.5f, 0.5f, 0.5f);
  }, glm::mat4(1.0f)), EMBER_STORAGE_FLOAT);
}

RenderIdentity identityOf(const Inputs& in) {
  return renderIdentity(in.settings, in.volume, in.environment, gridOf(in));
}

Inputs base() {
  Inputs in;
  in.settings.albedo = glm::vec3(0.5f);
  in.settings.environment = constantEnvironment(glm::vec3(0.25f));
  in.environment.present = true;
  in.environment.radiance = glm::vec3(0.25f);
  in.volume.emission.mode = EmissionMode::Grid;
  in.volume.emission.grid = "emission";
  return in;
}

}  // namespace

TEST(RenderIdentity, EveryClassOfSettingNamesItsKey) {
  const RenderIdentity reference = identityOf(base());
  EXPECT_EQ(describeDifferences(reference, identityOf(base())), "");
  const std::vector<std::pair<std::string, std::function<void(Inputs&)>>> edits = {
      {"film.width", [](Inputs& i) { i.settings.width = 300; }},
      {"film.crop", [](Inputs& i) { i.settings.crop = FilmRect{1, 2, 3, 4}; }},
      {"film.jitter", [](Inputs& i) { i.settings.pixelJitter = false; }},
      {"camera.position", [](Inputs& i) { i.settings.camera.position.x += 1e-6f; }},
      {"camera.fov_deg", [](Inputs& i) { i.settings.camera.fovDeg = 36.0f; }},
      {"integrator.seed", [](Inputs& i) { i.settings.seed = 2; }},
      {"integrator.estimator", [](Inputs& i) { i.settings.estimator = EMBER_ESTIMATOR_LINE; }},
      {"integrator.technique", [](Inputs& i) { i.settings.technique = EMBER_TECHNIQUE_FNEE; }},
      {"integrator.max_depth", [](Inputs& i) { i.settings.maxDepth = 3; }},
      {"volume.sigma_t_scale", [](Inputs& i) { i.volume.sigmaTScale = 2.0f; }},
      {"volume.albedo", [](Inputs& i) { i.settings.albedo = glm::vec3(0.6f); }},
      {"volume.phase_g", [](Inputs& i) { i.settings.phaseG = 0.2f; }},
      {"volume.filter", [](Inputs& i) { i.settings.filter = EMBER_FILTER_NEAREST; }},
      {"volume.emission.scale", [](Inputs& i) { i.volume.emission.scale = 3.0f; }},
      {"volume.emission.weighting", [](Inputs& i) { i.volume.emission.weighting = EmissionWeighting::Absorption; }},
      {"volume.content", [](Inputs& i) { i.voxel = 2.5f; }},  // the VDB changed under the same keys
      {"environment.radiance", [](Inputs& i) { i.environment.radiance = glm::vec3(0.5f); }},
      {"environment.content", [](Inputs& i) { i.settings.environment = constantEnvironment(glm::vec3(0.5f)); }},
      {"environment.present", [](Inputs& i) { i.settings.environment = nullptr; }},
  };
  for (auto& [key, edit] : edits) {
    Inputs in = base();
    edit(in);
    const std::string d = describeDifferences(reference, identityOf(in));
    EXPECT_NE(d.find(key), std::string::npos) << key << ": " << d;
  }
}

TEST(RenderIdentity, WhatChangesNoSampleLeavesItAlone) {
  const RenderIdentity reference = identityOf(base());
  Inputs in = base();
  in.settings.wavePaths = 123;
  in.settings.megakernel = true;
  in.settings.compactPaths = false;
  in.settings.specialise = false;
  in.settings.filmChunkPixels = 77;
  EXPECT_EQ(describeDifferences(reference, identityOf(in)), "");
  // Without scattering the technique and depth change nothing either.
  Inputs a = base(), b = base();
  a.settings.albedo = b.settings.albedo = glm::vec3(0.0f);
  b.settings.technique = EMBER_TECHNIQUE_FNEE;
  b.settings.maxDepth = 2;
  EXPECT_EQ(describeDifferences(identityOf(a), identityOf(b)), "");
}

TEST(RenderIdentity, SerialisesAndParsesBack) {
  const RenderIdentity id = identityOf(base());
  const RenderIdentity back = RenderIdentity::parse(id.serialise());
  EXPECT_EQ(back.fields, id.fields);
  ASSERT_NE(id.find("film_format"), nullptr);
  EXPECT_EQ(*id.find("film_format"), std::to_string(kFilmFormatVersion));
  EXPECT_THROW(RenderIdentity::parse("no equals sign\n"), InputError);
  RenderIdentity fewer = id;
  fewer.fields.pop_back();
  EXPECT_NE(describeDifferences(fewer, id).find("not in the saved render"), std::string::npos);
  EXPECT_NE(describeDifferences(id, fewer).find("absent"), std::string::npos);
}
