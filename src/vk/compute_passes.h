// The pipelines of ember's compute passes: one descriptor set layout (every
// binding in shaders/shared/bindings.h is a storage buffer), one pipeline layout
// with the push constants of shaders/lib/resources.glsl, and one pipeline per
// (pass name, specialisation constants), created on first use.
#pragma once
#include <array>
#include <map>
#include <string>
#include <tuple>

#include "shared/bindings.h"
#include "vk/context.h"

namespace ember::vkx {

struct PushConstants {
  uint32_t sampleIndex = 0;  // first sample of the wave
  uint32_t pathCount = 0;    // path slots of the wave (pixels x samples per pixel in the wave)
  uint32_t compacted = 0;  // per-path passes read the live-path list (shaders/lib/resources.glsl)
};

// Values of the specialisation constants, by EMBER_SPEC_* id.
struct SpecConstants {
  uint32_t filter = EMBER_FILTER_TRILINEAR;
  uint32_t storage = EMBER_STORAGE_FLOAT;
  uint32_t estimator = EMBER_ESTIMATOR_LINE;
  uint32_t combinedWeight = EMBER_WEIGHT_MAJORANT;
  uint32_t technique = EMBER_TECHNIQUE_PT;
  uint32_t effects = EMBER_EFFECTS_ALL;  // EMBER_EFFECT_* bits the pipeline may meet
  auto key() const { return std::tuple(filter, storage, estimator, combinedWeight, technique, effects); }
};

class ComputePasses {
 public:
  ComputePasses(const Context& ctx, const std::array<const Buffer*, EMBER_BINDING_COUNT>& buffers);

  // Binds the pass, pushes constants and dispatches ceil(invocations / workgroup) groups.
  void dispatch(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec, const PushConstants& push,
                uint32_t invocations);

  // Makes every shader write before it visible to every shader read and write after it.
  // The same with the workgroup count read from `args` at `offset` (VkDispatchIndirectCommand).
  void dispatchIndirect(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec, const PushConstants& push,
                        const Buffer& args, vk::DeviceSize offset);

  // Seconds spent creating pipelines so far (shader compilation on lavapipe).
  double pipelineSeconds() const { return pipelineSeconds_; }

  static void shaderBarrier(vk::CommandBuffer cb);
  // Makes shader writes visible to indirect-argument reads and shaders after it.
  static void indirectBarrier(vk::CommandBuffer cb);
  // Orders shader accesses before a transfer write (fill) after it.
  static void shaderToTransferBarrier(vk::CommandBuffer cb);
  // Makes transfer writes (fills) visible to shaders after it.
  static void transferBarrier(vk::CommandBuffer cb);
  // Makes every shader write visible to host reads after the fence.
  static void hostBarrier(vk::CommandBuffer cb);

 private:
  vk::Pipeline pipeline(const std::string& pass, const SpecConstants& spec);
  void bind(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec, const PushConstants& push);

  const Context& ctx_;
  vk::raii::DescriptorSetLayout setLayout_ = nullptr;
  vk::raii::PipelineLayout pipelineLayout_ = nullptr;
  vk::raii::DescriptorPool pool_ = nullptr;
  vk::raii::DescriptorSet set_ = nullptr;
  std::map<std::string, vk::raii::ShaderModule> modules_;
  double pipelineSeconds_ = 0;
  std::map<std::tuple<std::string, uint32_t, uint32_t, uint32_t, uint32_t, uint32_t, uint32_t>, vk::raii::Pipeline> pipelines_;
};

}  // namespace ember::vkx
