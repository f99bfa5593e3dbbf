#include "vk/compute_passes.h"

#include <algorithm>
#include <chrono>

#include <stdexcept>
#include <vector>

#include "vk/shader_library.h"

namespace ember::vkx {

ComputePasses::ComputePasses(const Context& ctx, const std::array<const Buffer*, EMBER_BINDING_COUNT>& buffers,
                             const std::vector<const Buffer*>& filmChunks)
    : ctx_(ctx) {
  const auto& dev = ctx.device();
  std::vector<vk::DescriptorSetLayoutBinding> bindings;
  for (uint32_t b = 0; b < EMBER_BINDING_COUNT; ++b)
    bindings.emplace_back(b, vk::DescriptorType::eStorageBuffer, 1, vk::ShaderStageFlagBits::eCompute);
  setLayout_ = vk::raii::DescriptorSetLayout(dev, vk::DescriptorSetLayoutCreateInfo({}, bindings));
  vk::PushConstantRange range(vk::ShaderStageFlagBits::eCompute, 0, sizeof(PushConstants));
  vk::DescriptorSetLayout layouts[] = {*setLayout_};
  pipelineLayout_ = vk::raii::PipelineLayout(dev, vk::PipelineLayoutCreateInfo({}, layouts, range));

  const uint32_t setCount = std::max<uint32_t>(1, uint32_t(filmChunks.size()));
  vk::DescriptorPoolSize size(vk::DescriptorType::eStorageBuffer, EMBER_BINDING_COUNT * setCount);
  pool_ = vk::raii::DescriptorPool(dev, vk::DescriptorPoolCreateInfo(vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet, setCount, size));
  std::vector<vk::DescriptorSetLayout> setLayouts(setCount, *setLayout_);
  vk::raii::DescriptorSets sets(dev, vk::DescriptorSetAllocateInfo(*pool_, setLayouts));
  for (auto& s : sets) sets_.push_back(std::move(s));

  std::vector<vk::DescriptorBufferInfo> infos;
  infos.reserve(size_t(EMBER_BINDING_COUNT) * setCount);
  std::vector<vk::WriteDescriptorSet> writes;
  for (uint32_t k = 0; k < setCount; ++k)
    for (uint32_t b = 0; b < EMBER_BINDING_COUNT; ++b) {
      const Buffer* buffer = b == EMBER_BINDING_FILM && !filmChunks.empty() ? filmChunks[k] : buffers[b];
      if (!buffer) throw std::logic_error("ComputePasses: binding without a buffer");
      infos.emplace_back(*buffer->buffer, 0, VK_WHOLE_SIZE);
      writes.emplace_back(*sets_[k], b, 0, 1, vk::DescriptorType::eStorageBuffer, nullptr, &infos.back());
    }
  dev.updateDescriptorSets(writes, {});
}

vk::Pipeline ComputePasses::pipeline(const std::string& pass, const SpecConstants& spec) {
  auto key = std::pair(pass, spec.values());
  auto it = pipelines_.find(key);
  if (it != pipelines_.end()) return *it->second;

  auto mit = modules_.find(pass);
  if (mit == modules_.end()) {
    auto words = shaderSpirv(pass);
    if (words.empty()) throw std::logic_error("no embedded shader named " + pass);
    mit = modules_.emplace(pass, vk::raii::ShaderModule(ctx_.device(), vk::ShaderModuleCreateInfo({}, words.size_bytes(), words.data()))).first;
  }
  const std::array<uint32_t, EMBER_SPEC_COUNT> values = spec.values();
  std::array<vk::SpecializationMapEntry, EMBER_SPEC_COUNT> entries;
  for (uint32_t k = 0; k < EMBER_SPEC_COUNT; ++k) entries[k] = vk::SpecializationMapEntry(kSpecConstantIds[k], 4 * k, 4);
  vk::SpecializationInfo si(EMBER_SPEC_COUNT, entries.data(), sizeof(values), values.data());
  vk::PipelineShaderStageCreateInfo stage({}, vk::ShaderStageFlagBits::eCompute, *mit->second, "main", &si);
  vk::ComputePipelineCreateInfo ci({}, stage, *pipelineLayout_);
  auto t0 = std::chrono::steady_clock::now();
  vk::raii::Pipeline p(ctx_.device(), ctx_.pipelineCache().cache(), ci);
  ctx_.pipelineCache().pipelineCreated();
  pipelineSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ctx_.setDebugName(vk::ObjectType::ePipeline, uint64_t(static_cast<VkPipeline>(*p)), pass.c_str());
  return *pipelines_.emplace(key, std::move(p)).first->second;
}

void ComputePasses::bind(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec, const PushConstants& push,
                         uint32_t set) {
  vk::Pipeline p = pipeline(pass, spec);
  cb.bindPipeline(vk::PipelineBindPoint::eCompute, p);
  cb.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *pipelineLayout_, 0, *sets_.at(set), {});
  cb.pushConstants(*pipelineLayout_, vk::ShaderStageFlagBits::eCompute, 0, sizeof(PushConstants), &push);
}

void ComputePasses::dispatch(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec,
                             const PushConstants& push, uint32_t invocations, uint32_t set) {
  bind(cb, pass, spec, push, set);
  cb.dispatch((invocations + EMBER_WORKGROUP_SIZE - 1) / EMBER_WORKGROUP_SIZE, 1, 1);
  if (profiler_) profiler_->mark(cb, pass);
}

void ComputePasses::dispatchIndirect(vk::CommandBuffer cb, const std::string& pass, const SpecConstants& spec,
                                     const PushConstants& push, const Buffer& args, vk::DeviceSize offset, uint32_t set) {
  bind(cb, pass, spec, push, set);
  cb.dispatchIndirect(*args.buffer, offset);
  if (profiler_) profiler_->mark(cb, pass);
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
