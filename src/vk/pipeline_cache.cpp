#include "vk/pipeline_cache.h"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <vector>

#include "io/atomic_file.h"
#include "vk/shader_library.h"

namespace ember::vkx {

namespace {

std::filesystem::path cacheDir() {
  if (const char* d = std::getenv("EMBER_PIPELINE_CACHE_DIR")) {
    if (std::string(d) == "off") return {};
    return d;
  }
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "ember";
  if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".cache" / "ember";
  return {};
}

}  // namespace

PipelineCache::PipelineCache(const vk::raii::Device& device, const vk::PhysicalDeviceProperties& properties) {
  std::filesystem::path dir = cacheDir();
  std::vector<char> data;
  if (!dir.empty()) {
    std::string uuid;
    for (uint8_t b : properties.pipelineCacheUUID) uuid += fmt::format("{:02x}", b);
    path_ = dir / fmt::format("pipelines-{}-{:016x}.bin", uuid, shaderSetHash());
    std::ifstream f(path_, std::ios::binary);
    if (f) data.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  try {
    cache_ = vk::raii::PipelineCache(device, vk::PipelineCacheCreateInfo({}, data.size(), data.data()));
    loadedBytes_ = data.size();
  } catch (const vk::SystemError&) {  // a corrupt file: start empty
    cache_ = vk::raii::PipelineCache(device, vk::PipelineCacheCreateInfo());
  }
}

PipelineCache::~PipelineCache() {
  if (!dirty_ || path_.empty()) return;
  try {
    std::vector<uint8_t> data = cache_.getData();
    std::filesystem::create_directories(path_.parent_path());
    // Atomic: concurrent runs never see a half-written file.
    writeFileAtomically(path_, std::string_view(reinterpret_cast<const char*>(data.data()), data.size()));
  } catch (const std::exception& e) {
    std::cerr << fmt::format("ember: warning: cannot save the pipeline cache {} ({})\n", path_.string(), e.what());
  }
}

}  // namespace ember::vkx
