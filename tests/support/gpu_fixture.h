// Shared set-up of GPU tests: one Vulkan context per test binary, validation on
// (EMBER_VALIDATION=1 from ctest), and a check that no validation message appeared.
#pragma once
#include <gtest/gtest.h>

#include <vector>

#include "render/renderer.h"
#include "vk/context.h"
#include "volume/bricks/brick_grid.h"

namespace ember::test {

const vkx::Context& gpuContext();

class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override { messagesBefore_ = vkx::validationMessageCount(); }
  void TearDown() override {
    EXPECT_EQ(vkx::validationMessageCount(), messagesBefore_) << "Vulkan validation reported problems";
  }

 private:
  uint32_t messagesBefore_ = 0;
};

// Removes the EMBER_BRICK_VACUUM_EMISSION flags, as if the build had not found
// emission where sigma_t = 0: the point and majorant-weighted estimators then
// score it only at collisions, which cannot happen there (negative controls).
void dropVacuumEmissionFlags(BrickGrid& grid);

// A 20^3 emissive blob of voxel size 0.1 (density falling linearly from 20 at
// its centre to 0 at radius 9 voxels, emission proportional to it), in `storage`.
BrickGrid blobVolume(uint32_t storage);

// Mean over all pixels and samples of channel 0 of a rendered film.
double filmMean(const Renderer& r);

// Mean of independent runs and its standard error (from their spread, >= 2 runs).
struct MeanAndError {
  double mean = 0, standardError = 0;
};
MeanAndError meanOfRuns(const std::vector<double>& runs);

}  // namespace ember::test
