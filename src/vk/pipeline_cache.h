// The Vulkan pipeline cache kept on disk between runs, so a second render does
// not compile its pipelines again. The file is named by the device's
// pipelineCacheUUID (driver build) and a hash of ember's embedded SPIR-V:
// $EMBER_PIPELINE_CACHE_DIR, else $XDG_CACHE_HOME/ember, else ~/.cache/ember;
// EMBER_PIPELINE_CACHE_DIR=off disables it. Unreadable or foreign files are
// ignored (the driver validates the header); a failed save only warns.
#pragma once
#include <filesystem>

#include <vulkan/vulkan_raii.hpp>

namespace ember::vkx {

class PipelineCache {
 public:
  PipelineCache(const vk::raii::Device& device, const vk::PhysicalDeviceProperties& properties);
  ~PipelineCache();  // writes the cache back when pipelines were added
  PipelineCache(const PipelineCache&) = delete;
  PipelineCache& operator=(const PipelineCache&) = delete;

  const vk::raii::PipelineCache& cache() const { return cache_; }
  void pipelineCreated() { dirty_ = true; }
  const std::filesystem::path& path() const { return path_; }  // empty: disabled
  size_t loadedBytes() const { return loadedBytes_; }

 private:
  vk::raii::PipelineCache cache_ = nullptr;
  std::filesystem::path path_;
  size_t loadedBytes_ = 0;
  bool dirty_ = false;
};

}  // namespace ember::vkx
