// Ratio-tracked shadow transmittance on the GPU (lib/next_event.glsl), roulette
// on faint rays included, against exp(-tau) along rays through a homogeneous
// box with a loose majorant (a test hook: every tentative collision then keeps
// 1 - 1/scale of the weight, so T falls gradually and most of the answer
// passes the roulette). Mean of the estimates within 4 standard errors from
// their own spread; a broken roulette (a survivor's weight 0.7x) fails it.
#include <cmath>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "support/gpu_fixture.h"
#include "support/probe.h"
#include "volume/bricks/brick_grid.h"

using namespace ember;
using ember::test::GpuTest;

TEST_F(GpuTest, ShadowTransmittanceIsUnbiasedThroughRoulette) {
  // A 32^3 box of sigma_t = 4 in the unit cube (nearest filter: constant up to its faces).
  const float sigma = 4.0f;
  BrickGrid grid = buildBrickGrid(makeVolumeField(glm::ivec3(32), [=](glm::ivec3) { return glm::vec4(sigma, 0, 0, 0); },
                                                  glm::scale(glm::mat4(1.0f), glm::vec3(1.0f / 32))),
                                  EMBER_STORAGE_FLOAT, /*majorantScale=*/4.0f);
  gpu::FrameConstants fc{};
  fc.seed = 7;
  fc.max_steps = 1u << 20;
  // From the box's centre along +x and along a diagonal: world lengths 0.5 and 0.5 sqrt(3).
  const float c = 15.5f / 32;
  for (glm::vec3 dir : {glm::vec3(1, 0, 0), glm::normalize(glm::vec3(1, 1, 1))}) {
    const double length = std::min({(32.0f / 32 - 1.0f / 64 - c) / dir.x, (32.0f / 32 - 1.0f / 64 - c) / dir.y,
                                     (32.0f / 32 - 1.0f / 64 - c) / dir.z});
    const double exact = std::exp(-double(sigma) * length);
    std::vector<gpu::PathState> paths(1u << 18);
    for (uint32_t i = 0; i < paths.size(); ++i) {
      paths[i] = gpu::PathState{};
      paths[i].origin = glm::vec3(c);
      paths[i].direction = dir;
      paths[i].pixel = i;
      paths[i].sample_index = 0;
    }
    vkx::SpecConstants spec;
    spec.filter = EMBER_FILTER_NEAREST;
    test::runProbe("transmittance_probe", fc, &grid, nullptr, paths, spec);
    double sum = 0, sumSq = 0, steps = 0;
    for (const auto& p : paths) {
      sum += p.radiance.x;
      sumSq += double(p.radiance.x) * p.radiance.x;
      steps += p.steps;
    }
    const double n = double(paths.size()), mean = sum / n;
    const double se = std::sqrt(std::max(0.0, sumSq / n - mean * mean) / (n - 1));
    EXPECT_NEAR(mean, exact, 4.0 * se) << "direction " << dir.x << "," << dir.y << "," << dir.z << ": exact " << exact
                                       << ", standard error " << se << ", steps a ray " << steps / n;
  }
}
