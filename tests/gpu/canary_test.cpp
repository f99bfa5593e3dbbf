// Mesa 22.3's lavapipe silently stops every shader invocation after ~65535 loop
// iterations; this canary fails on such a driver.
#include <array>

#include "support/gpu_fixture.h"
#include "vk/compute_passes.h"

using namespace ember;
using ember::test::GpuTest;

TEST_F(GpuTest, LongShaderLoopCountsExactly) {
  const auto& ctx = test::gpuContext();
  const uint32_t invocations = 128, iterations = 200000;
  std::array<vkx::Buffer, EMBER_BINDING_COUNT> buffers;
  std::array<const vkx::Buffer*, EMBER_BINDING_COUNT> bound{};
  for (uint32_t b = 0; b < EMBER_BINDING_COUNT; ++b) {
    buffers[b] = ctx.createStorageBuffer(b == EMBER_BINDING_COUNTERS ? 4 * (invocations + 1) : 512, "canary");
    bound[b] = &buffers[b];
  }
  vkx::ComputePasses passes(ctx, bound);
  ctx.submitAndWait([&](vk::CommandBuffer cb) {
    gpu::PushConstants pc{};
    pc.sample_index = iterations;
    pc.path_count = invocations;
    passes.dispatch(cb, "loop_canary", {}, pc, invocations);
    vkx::ComputePasses::hostBarrier(cb);
  });
  const uint32_t* counts = buffers[EMBER_BINDING_COUNTERS].as<uint32_t>();
  for (uint32_t i = 0; i < invocations; ++i) ASSERT_EQ(counts[1 + i], iterations) << "invocation " << i << " on " << ctx.driverInfo();
}
