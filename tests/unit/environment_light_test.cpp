// The lat-long mapping and the host tables of environment maps: the mapping's
// conventions, texel solid angles summing to 4 pi, the sampling density
// integrating to 1, halving keeping the mean, and bad maps refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "light/environment_light.h"
#include "scene/scene.h"
#include "shared/environment_mapping.h"

using namespace ember;

namespace {

Image gradientMap(uint32_t w, uint32_t h) {
  Image img;
  img.width = w;
  img.height = h;
  img.rgb.resize(size_t(w) * h);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) img.at(x, y) = glm::vec3(1.0f + float(x), 0.5f * float(y), x == 3 && y == 2 ? 500.0f : 0.0f);
  return img;
}

}  // namespace

TEST(EnvironmentMapping, Conventions) {
  const glm::uvec2 size(64, 32);
  // -z looks at the centre column, at the horizon.
  EXPECT_EQ(gpu::latlong_texel(glm::vec3(0, 0, -1), size), glm::uvec2(32, 16));
  // +x is a quarter turn to the right, -x to the left; +z is the seam.
  EXPECT_EQ(gpu::latlong_texel(glm::vec3(1, 0, 0), size).x, 48u);
  EXPECT_EQ(gpu::latlong_texel(glm::vec3(-1, 0, 0), size).x, 16u);
  EXPECT_EQ(gpu::latlong_texel(glm::normalize(glm::vec3(1e-3f, 0, 1)), size).x, 63u);
  // Up is row 0, down the last row.
  EXPECT_EQ(gpu::latlong_texel(glm::vec3(0, 1, 0), size).y, 0u);
  EXPECT_EQ(gpu::latlong_texel(glm::vec3(0, -1, 0), size).y, 31u);
}

TEST(EnvironmentMapping, DirectionsInATexelMapBackToIt) {
  const glm::uvec2 size(37, 19);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.02f, 0.98f);  // away from texel edges (float rounding there)
  for (uint32_t y = 0; y < size.y; ++y)
    for (uint32_t x = 0; x < size.x; ++x) {
      glm::vec3 w = gpu::latlong_direction_in_texel(glm::uvec2(x, y), size, u(rng), u(rng));
      EXPECT_NEAR(glm::length(w), 1.0f, 1e-5f);
      EXPECT_EQ(gpu::latlong_texel(w, size), glm::uvec2(x, y));
    }
}

TEST(EnvironmentMapping, TexelSolidAnglesCoverTheSphere) {
  const glm::uvec2 size(16, 9);
  double sum = 0;
  for (uint32_t y = 0; y < size.y; ++y) sum += size.x * double(gpu::latlong_texel_solid_angle(y, size));
  EXPECT_NEAR(sum, 4.0 * M_PI, 1e-5);
}

TEST(EnvironmentLight, TexelProbabilitiesSumToOneAndMatchThePdf) {
  auto env = environmentFromImage("test", gradientMap(8, 4), glm::vec3(2.0f), glm::mat3(1.0f), nullptr);
  double sum = 0;
  for (uint32_t y = 0; y < 4; ++y)
    for (uint32_t x = 0; x < 8; ++x) {
      double p = env->texelProbability(x, y);
      sum += p;
      // The realised probability (alias table) is the nominal weight share to a few 2^-32.
      double nominal = double(gpu::environment_texel_weight(gradientMap(8, 4).at(x, y))) *
                       gpu::latlong_texel_solid_angle(y, glm::uvec2(8, 4)) / env->totalWeight;
      EXPECT_NEAR(p, nominal, 1e-6 * nominal);
      glm::vec3 w = gpu::latlong_direction_in_texel(glm::uvec2(x, y), glm::uvec2(8, 4), 0.5f, 0.5f);
      EXPECT_NEAR(env->pdf(w) * gpu::latlong_texel_solid_angle(y, glm::uvec2(8, 4)), p, 1e-6 * std::max(p, 1e-3));
      EXPECT_EQ(env->radiance(w), 2.0f * gradientMap(8, 4).at(x, y));
    }
  EXPECT_NEAR(sum, 1.0, 32 * std::ldexp(1.0, -23));  // the texels' pdf is stored in float
  EXPECT_EQ(env->alias.size(), 32u);  // every texel of the gradient has weight > 0
}

TEST(EnvironmentLight, RotationTurnsTheMapIntoTheWorld) {
  // rotate_deg y = 90 turns the map's centre (-z) to world -x.
  auto env = environmentFromImage("test", gradientMap(8, 4), glm::vec3(1.0f), environmentRotation({0, 90, 0}), nullptr);
  glm::vec3 centre = gpu::latlong_direction_in_texel(glm::uvec2(4, 1), glm::uvec2(8, 4), 0.5f, 0.5f);
  glm::vec3 world = env->worldFromEnv * centre;
  EXPECT_LT(world.x, -0.5f);
  EXPECT_EQ(env->radiance(world), gradientMap(8, 4).at(4, 1));
}

TEST(EnvironmentLight, HalvingKeepsTheMeanRadiance) {
  Image img = gradientMap(8, 4);
  glm::dvec3 mean(0);
  for (auto& v : img.rgb) mean += glm::dvec3(v);
  std::vector<std::string> warnings;
  auto env = environmentFromImage("test", img, glm::vec3(1.0f), glm::mat3(1.0f),
                                  [&](const std::string& m) { warnings.push_back(m); }, 8);
  ASSERT_EQ(env->width, 4u);
  ASSERT_EQ(env->height, 2u);
  ASSERT_EQ(warnings.size(), 1u);
  glm::dvec3 got(0);
  for (auto& t : env->texels) got += glm::dvec3(t.radiance);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c] / 8.0, mean[c] / 32.0, 1e-5 * mean[c]);
  // Odd sizes fold the last row and column into their neighbours.
  auto odd = environmentFromImage("test", gradientMap(9, 5), glm::vec3(1.0f), glm::mat3(1.0f), nullptr, 8);
  EXPECT_EQ(odd->width * odd->height, 8u);
}

TEST(EnvironmentLight, RefusesBadMaps) {
  Image black = gradientMap(4, 2);
  for (auto& v : black.rgb) v = glm::vec3(0.0f);
  EXPECT_THROW(environmentFromImage("sky.exr", black, glm::vec3(1), glm::mat3(1), nullptr), InputError);
  Image bad = gradientMap(4, 2);
  bad.at(1, 1).y = -1.0f;
  try {
    environmentFromImage("sky.exr", bad, glm::vec3(1), glm::mat3(1), nullptr);
    FAIL() << "negative texel accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sky.exr: texel (1, 1)"), std::string::npos) << e.what();
  }
  bad.at(1, 1).y = std::nanf("");
  EXPECT_THROW(environmentFromImage("sky.exr", bad, glm::vec3(1), glm::mat3(1), nullptr), InputError);
}
