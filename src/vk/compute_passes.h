// The pipelines of ember's compute passes: one descriptor set layout (every
// binding in shaders/shared/bindings.h is a storage buffer), one pipeline layout
// with the push constants of shaders/shared/gpu_types.h, and one pipeline per
// (pass name, specialisation constants), created on first use. A pass may run
// with one of several descriptor sets that differ in their film chunk.
#pragma once
#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "shared/bindings.h"
#include "shared/gpu_types.h"
#include "vk/context.h"
#include "vk/pass_profiler.h"

namespace ember::vkx {

using PushConstants = gpu::PushConstants;

// Values of the specialisation constants: members, defaults and ids come from
// EMBER_SPEC_CONSTANTS (shaders/shared/bindings.h), as the shaders' declarations do.
struct SpecConstants {
#define EMBER_SPEC_MEMBER(id, glslName, member, defaultValue) uint32_t member = defaultValue;
  EMBER_SPEC_CONSTANTS(EMBER_SPEC_MEMBER)
#undef EMBER_SPEC_MEMBER
  // Values indexed by constant id.
  std::array<uint32_t, EMBER_SPEC_COUNT> values() const {
#define EMBER_SPEC_VALUE(id, glslName, member, defaultValue) member,
    return {EMBER_SPEC_CONSTANTS(EMBER_SPEC_VALUE)};
#undef EMBER_SPEC_VALUE
  }
};

// Constant ids in the order of SpecConstants::values() (0, 1, ... by the list's contract).
inline constexpr std::array<uint32_t, EMBER_SPEC_COUNT> kSpecConstantIds = {
#define EMBER_SPEC_ID(id, glslName, member, defaultValue) id,
    EMBER_SPEC_CONSTANTS(EMBER_SPEC_ID)
#undef EMBER_SPEC_ID
};

class ComputePasses {
 public:
  // `buffers` bind every descriptor set; `filmChunks` (if any) gives set k its
  // own EMBER_BINDING_FILM buffer instead (set 0 when empty: buffers' film).
  ComputePasses(const Context& ctx, const std::array<const Buffer*, EMBER_BINDING_COUNT>& buffers,
                const std::vector<const Buffer*>& filmChunks = {});

  // Binds the pass, pushes constants and dispatches ceil(invocations / workgroup) groups.
  void dispatch(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec, const PushConstants& push,
                uint32_t invocations, uint32_t set = 0);

  // Makes every shader write before it visible to every shader read and write after it.
  // The same with the workgroup count read from `args` at `offset` (VkDispatchIndirectCommand).
  void dispatchIndirect(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec, const PushConstants& push,
                        const Buffer& args, vk::DeviceSize offset, uint32_t set = 0);

  // Times every dispatch from now on (null: none); the caller brackets its submits with begin/collect.
  void setProfiler(PassProfiler* profiler) { profiler_ = profiler; }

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
  void bind(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec, const PushConstants& push, uint32_t set);

  const Context& ctx_;
  vk::raii::DescriptorSetLayout setLayout_ = nullptr;
  vk::raii::PipelineLayout pipelineLayout_ = nullptr;
  vk::raii::DescriptorPool pool_ = nullptr;
  std::vector<vk::raii::DescriptorSet> sets_;
  std::map<std::string, vk::raii::ShaderModule> modules_;
  double pipelineSeconds_ = 0;
  PassProfiler* profiler_ = nullptr;
  std::map<std::pair<std::string, std::array<uint32_t, EMBER_SPEC_COUNT>>, vk::raii::Pipeline> pipelines_;
};

}  // namespace ember::vkx
