// Pins the host/device struct layouts (scalar block layout): a change here must
// be a deliberate change of both sides of the contract.
#include <gtest/gtest.h>

#include <cstddef>

#include "shared/gpu_types.h"

using namespace ember::gpu;

TEST(GpuTypes, LayoutsMatchScalarBlockLayout) {
  EXPECT_EQ(sizeof(CameraParams), 64u);
  EXPECT_EQ(offsetof(CameraParams, up), 48u);
  EXPECT_EQ(offsetof(CameraParams, projection), 60u);
  EXPECT_EQ(sizeof(BrickGridInfo), 176u);
  EXPECT_EQ(offsetof(BrickGridInfo, words_per_voxel), 156u);
  EXPECT_EQ(offsetof(BrickGridInfo, brick_dims), 128u);
  EXPECT_EQ(offsetof(BrickGridInfo, voxel_world_length), 172u);
  EXPECT_EQ(sizeof(EnvironmentInfo), 96u);
  EXPECT_EQ(offsetof(EnvironmentInfo, present), 76u);
  EXPECT_EQ(offsetof(EnvironmentInfo, alias_count), 88u);
  EXPECT_EQ(sizeof(EnvironmentTexel), 16u);
  EXPECT_EQ(offsetof(FrameConstants, motion), 416u);
  EXPECT_EQ(sizeof(MotionInfo), 144u + 32u * EMBER_MOTION_MAX_KEYS);
  EXPECT_EQ(offsetof(FrameConstants, velocity), 416u + sizeof(MotionInfo));
  EXPECT_EQ(sizeof(VelocityInfo), 40u);
  EXPECT_EQ(offsetof(VelocityInfo, cell_dims), 24u);
  EXPECT_EQ(sizeof(VelocityCell), 64u);
  EXPECT_EQ(offsetof(VelocityCell, slice_majorant), 32u);
  EXPECT_EQ(offsetof(VelocityCell, active_box), 24u);
  EXPECT_EQ(offsetof(FrameConstants, path_sampler), 416u + sizeof(MotionInfo) + sizeof(VelocityInfo));
  EXPECT_EQ(sizeof(FrameConstants), 416u + sizeof(MotionInfo) + sizeof(VelocityInfo) + 16u);
  EXPECT_EQ(offsetof(FrameConstants, emission_max), 384u);
  EXPECT_EQ(offsetof(FrameConstants, pixel_jitter), 388u);
  EXPECT_EQ(offsetof(FrameConstants, effects), 392u);
  EXPECT_EQ(offsetof(FrameConstants, film_origin), 396u);
  EXPECT_EQ(offsetof(FrameConstants, film_extent), 404u);
  EXPECT_EQ(offsetof(FrameConstants, voxel_page_shift), 412u);
  EXPECT_EQ(sizeof(PushConstants), 32u);  // well inside the 128 bytes every device allows
  EXPECT_EQ(offsetof(PushConstants, compacted), 8u);
  EXPECT_EQ(offsetof(PushConstants, film_base), 20u);
  EXPECT_EQ(offsetof(FrameConstants, environment), 288u);
  EXPECT_EQ(offsetof(FrameConstants, grid), 64u);
  EXPECT_EQ(offsetof(FrameConstants, film_size), 240u);
  EXPECT_EQ(offsetof(FrameConstants, max_steps), 252u);
  EXPECT_EQ(offsetof(FrameConstants, albedo), 256u);
  EXPECT_EQ(offsetof(FrameConstants, max_depth), 272u);
  EXPECT_EQ(sizeof(AliasSlot), 12u);
  EXPECT_EQ(sizeof(BrickHeader), 56u);
  EXPECT_EQ(sizeof(BrickTableAddresses), 40u);
  EXPECT_EQ(offsetof(BrickTableAddresses, emission), 24u);
  EXPECT_EQ(offsetof(BrickTableAddresses, emission_page_shift), 36u);
  EXPECT_EQ(offsetof(BrickHeader, active_box), 48u);
  EXPECT_EQ(offsetof(BrickHeader, value_min), 16u);
  EXPECT_EQ(sizeof(PathState), 84u);
  EXPECT_EQ(offsetof(PathState, time), 80u);
  EXPECT_EQ(offsetof(PathState, depth), 64u);
  EXPECT_EQ(offsetof(PathState, steps), 60u);
  EXPECT_EQ(sizeof(FilmPixel), 136u);
  EXPECT_EQ(offsetof(FilmPixel, replicate0_sum), 112u);
  EXPECT_EQ(offsetof(FilmPixel, sum_lo), 64u);
}
