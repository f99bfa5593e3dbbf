#include "vk/compute_passes.h"

#include <chrono>

#include <stdexcept>
#include <vector>

#include "vk/shader_library.h"

namespace ember::vkx {

ComputePasses::ComputePasses(const Context& ctx, const std::array<const Buffer*, EMBER_BINDING_COUNT>& buffers)
    : ctx_(ctx) {
  const auto& dev = ctx.device();
  std::vector<vk::DescriptorSetLayoutBinding> bindings;
  for (uint32_t b = 0; b < EMBER_BINDING_COUNT; ++b)
    bindings.emplace_back(b, vk::DescriptorType::eStorageBuffer, 1, vk::ShaderStageFlagBits::eCompute);
  setLayout_ = vk::raii::DescriptorSetLayout(dev, vk::DescriptorSetLayoutCreateInfo({}, bindings));
  vk::PushConstantRange range(vk::ShaderStageFlagBits::eCompute, 0, sizeof(PushConstants));
  vk::DescriptorSetLayout layouts[] = {*setLayout_};
  pipelineLayout_ = vk::raii::PipelineLayout(dev, vk::PipelineLayoutCreateInfo({}, layouts, range));

  vk::DescriptorPoolSize size(vk::DescriptorType::eStorageBuffer, EMBER_BINDING_COUNT);
  pool_ = vk::raii::DescriptorPool(dev, vk::DescriptorPoolCreateInfo(vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet, 1, size));
  vk::raii::DescriptorSets sets(dev, vk::DescriptorSetAllocateInfo(*pool_, layouts));
  set_ = std::move(sets[0]);

  std::vector<vk::DescriptorBufferInfo> infos;
  infos.reserve(EMBER_BINDING_COUNT);
  std::vector<vk::WriteDescriptorSet> writes;
  for (uint32_t b = 0; b < EMBER_BINDING_COUNT; ++b) {
    if (!buffers[b]) throw std::logic_error("ComputePasses: binding without a buffer");
    infos.emplace_back(*buffers[b]->buffer, 0, VK_WHOLE_SIZE);
    writes.emplace_back(*set_, b, 0, 1, vk::DescriptorType::eStorageBuffer, nullptr, &infos.back());
  }
  dev.updateDescriptorSets(writes, {});
}

vk::Pipeline ComputePasses::pipeline(const std::string& pass, const SpecConstants& spec) {
  auto key = std::tuple_cat(std::tuple(pass), spec.key());
  auto it = pipelines_.find(key);
  if (it != pipelines_.end()) return *it->second;

  auto mit = modules_.find(pass);
  if (mit == modules_.end()) {
    auto words = shaderSpirv(pass);
    if (words.empty()) throw std::logic_error("no embedded shader named " + pass);
    mit = modules_.emplace(pass, vk::raii::ShaderModule(ctx_.device(), vk::ShaderModuleCreateInfo({}, words.size_bytes(), words.data()))).first;
  }
  const uint32_t values[] = {spec.filter, spec.storage, spec.estimator, spec.combinedWeight, spec.technique, spec.effects};
  const vk::SpecializationMapEntry entries[] = {{EMBER_SPEC_FILTER, 0, 4},
                                                {EMBER_SPEC_STORAGE, 4, 4},
                                                {EMBER_SPEC_ESTIMATOR, 8, 4},
                                                {EMBER_SPEC_COMBINED_WEIGHT, 12, 4},
                                                {EMBER_SPEC_TECHNIQUE, 16, 4},
                                                {EMBER_SPEC_EFFECTS, 20, 4}};
  vk::SpecializationInfo si(6, entries, sizeof(values), values);
  vk::PipelineShaderStageCreateInfo stage({}, vk::ShaderStageFlagBits::eCompute, *mit->second, "main", &si);
  vk::ComputePipelineCreateInfo ci({}, stage, *pipelineLayout_);
  auto t0 = std::chrono::steady_clock::now();
  vk::raii::Pipeline p(ctx_.device(), ctx_.pipelineCache().cache(), ci);
  ctx_.pipelineCache().pipelineCreated();
  pipelineSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ctx_.setDebugName(vk::ObjectType::ePipeline, uint64_t(static_cast<VkPipeline>(*p)), pass.c_str());
  return *pipelines_.emplace(key, std::move(p)).first->second;
}

void ComputePasses::bind(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec, const PushConstants& push) {
  vk::Pipeline p = pipeline(pass, spec);
  cb.bindPipeline(vk::PipelineBindPoint::eCompute, p);
  cb.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *pipelineLayout_, 0, *set_, {});
  cb.pushConstants(*pipelineLayout_, vk::ShaderStageFlagBits::eCompute, 0, sizeof(PushConstants), &push);
}

void ComputePasses::dispatch(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec,
                             const PushConstants& push, uint32_t invocations) {
  bind(cb, pass, spec, push);
  cb.dispatch((invocations + EMBER_WORKGROUP_SIZE - 1) / EMBER_WORKGROUP_SIZE, 1, 1);
}

void ComputePasses::dispatchIndirect(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec,
                                     const PushConstants& push, const Buffer& args, vk::DeviceSize offset) {
  bind(cb, pass, spec, push);
  cb.dispatchIndirect(*args.buffer, offset);
}

void ComputePasses::indirectBarrier(vk::CommandBuffer cb) {
  vk::MemoryBarrier mb(vk::AccessFlagBits::eShaderWrite,
                       vk::AccessFlagBits::eIndirectCommandRead | vk::AccessFlagBits::eShaderRead | vk::AccessFlagBits::eShaderWrite);
  cb.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader,
                     vk::PipelineStageFlagBits::eDrawIndirect | vk::PipelineStageFlagBits::eComputeShader, {}, mb, {}, {});
}

void ComputePasses::shaderToTransferBarrier(vk::CommandBuffer cb) {
  vk::MemoryBarrier mb(vk::AccessFlagBits::eShaderRead | vk::AccessFlagBits::eShaderWrite, vk::AccessFlagBits::eTransferWrite);
  cb.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eTransfer, {}, mb, {}, {});
}

void ComputePasses::transferBarrier(vk::CommandBuffer cb) {
  vk::MemoryBarrier mb(vk::AccessFlagBits::eTransferWrite, vk::AccessFlagBits::eShaderRead | vk::AccessFlagBits::eShaderWrite);
  cb.pipelineBarrier(vk::PipelineStageFlagBits::eTransfer, vk::PipelineStageFlagBits::eComputeShader, {}, mb, {}, {});
}

void ComputePasses::shaderBarrier(vk::CommandBuffer cb) {
  vk::MemoryBarrier mb(vk::AccessFlagBits::eShaderWrite, vk::AccessFlagBits::eShaderRead | vk::AccessFlagBits::eShaderWrite);
  cb.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eComputeShader, {}, mb, {}, {});
}

}  // namespace ember::vkx

namespace ember::vkx {
void ComputePasses::hostBarrier(vk::CommandBuffer cb) {
  vk::MemoryBarrier mb(vk::AccessFlagBits::eShaderWrite, vk::AccessFlagBits::eHostRead);
  cb.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eHost, {}, mb, {}, {});
}
}  // namespace ember::vkx
