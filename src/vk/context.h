// Vulkan instance, device and queue for headless compute (lavapipe by default),
// host-visible buffers, and submission with a bounded wait (lavapipe has no
// watchdog: an endless dispatch would otherwise hang the process).
#pragma once
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vulkan/vulkan_raii.hpp>

#include "shared/bindings.h"
#include "vk/pipeline_cache.h"

namespace ember::vkx {

struct ContextOptions {
  bool validation = false;       // also on when EMBER_VALIDATION=1 in the environment
  std::string device;            // index or name substring; empty = lavapipe, else the first device
  bool allowOldDriver = false;   // accept lavapipe older than Mesa 24 (truncates long loops)
};

struct Buffer {
  vk::raii::Buffer buffer = nullptr;
  vk::raii::DeviceMemory memory = nullptr;
  void* mapped = nullptr;        // persistently mapped, host-coherent
  vk::DeviceSize size = 0;
  vk::DeviceAddress address = 0; // shaders' address of byte 0 (createAddressedBuffer only)
  template <class T> T* as() const { return static_cast<T*>(mapped); }
};

// Validation messages (warnings and errors) seen by any context in this process.
uint32_t validationMessageCount();

// The device stopped working (driver crash, GPU reset or hang): nothing more can
// be submitted; what was written to disk before stays valid.
struct DeviceLost : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Test hook for the fault tests (tests/cli/faults_test.cpp), read once per process:
// EMBER_TEST_FAULT=device-lost:N makes the N-th submit report a lost device;
// EMBER_TEST_FAULT=out-of-device-memory:NAME makes allocating buffer NAME fail.
struct InjectedFault {
  std::string kind, argument;
};
const InjectedFault& injectedFault();

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const vk::raii::Device& device() const { return device_; }
  const vk::PhysicalDeviceProperties& properties() const { return properties_; }
  const std::string& deviceName() const { return deviceName_; }
  const std::string& driverInfo() const { return driverInfo_; }
  // Largest storage buffer the device binds whole and allocates in one piece (lavapipe: 128 MiB).
  uint64_t maxStorageBufferBytes() const {
    return std::min<uint64_t>(properties_.limits.maxStorageBufferRange, maxAllocationBytes_);
  }
  // Invocations one 1D dispatch of EMBER_WORKGROUP_SIZE groups can cover (lavapipe: 65535 groups).
  uint64_t maxDispatchInvocations() const { return uint64_t(properties_.limits.maxComputeWorkGroupCount[0]) * EMBER_WORKGROUP_SIZE; }
  // Size of the memory heap every buffer comes from (lavapipe: the machine's RAM,
  // or the process's cgroup memory limit where that is less).
  uint64_t heapBytes() const { return heapBytes_; }
  bool validationEnabled() const { return validation_; }

  // Host-visible, coherent storage buffer of at least `size` bytes, zero-filled.
  Buffer createStorageBuffer(vk::DeviceSize size, const char* debugName) const;
  // The same, read by shaders through its device address instead of a binding: up
  // to maxAddressedBufferBytes (lavapipe: 2 GiB, its largest allocation), not 128 MiB.
  Buffer createAddressedBuffer(vk::DeviceSize size, const char* debugName) const;
  uint64_t maxAddressedBufferBytes() const { return std::min<uint64_t>(maxBufferBytes_, maxAllocationBytes_); }
  // Whether host memory can be used as device memory in place (VK_EXT_external_memory_host;
  // lavapipe: yes), and the alignment its address and size need (lavapipe: 4 KiB).
  bool canImportHostMemory() const { return hostImportAlignment_ > 0; }
  // Whether the device is the CPU (lavapipe): its "device memory" is host memory,
  // so host memory used in place costs nothing (a GPU would read it over the bus).
  bool isCpuDevice() const { return properties_.deviceType == vk::PhysicalDeviceType::eCpu; }
  uint64_t hostImportAlignment() const { return hostImportAlignment_; }
  // An addressed buffer over `size` bytes of host memory at `host` (aligned to
  // hostImportAlignment, both), read by shaders in place: no copy, no second
  // allocation. The memory may be a read-only file mapping (the shaders only read
  // it); it must outlive the buffer.
  Buffer importHostBuffer(const void* host, vk::DeviceSize size, const char* debugName) const;

  // Records with `record`, submits and waits up to `timeoutSeconds`; throws on timeout.
  void submitAndWait(const std::function<void(vk::CommandBuffer)>& record, double timeoutSeconds = 600.0) const;

  void setDebugName(vk::ObjectType type, uint64_t handle, const char* name) const;

  // The on-disk pipeline cache every pipeline of this context goes through.
  PipelineCache& pipelineCache() const { return *pipelineCache_; }

 private:
  Buffer createBuffer(vk::DeviceSize size, const char* debugName, bool addressed) const;

  vk::raii::Context context_;
  vk::raii::Instance instance_ = nullptr;
  vk::raii::DebugUtilsMessengerEXT messenger_ = nullptr;
  vk::raii::PhysicalDevice physical_ = nullptr;
  vk::raii::Device device_ = nullptr;
  vk::raii::Queue queue_ = nullptr;
  vk::raii::CommandPool commandPool_ = nullptr;
  std::unique_ptr<PipelineCache> pipelineCache_;  // after device_: saved and destroyed before it
  vk::PhysicalDeviceProperties properties_;
  std::string deviceName_, driverInfo_;
  uint32_t queueFamily_ = 0;
  uint64_t hostImportAlignment_ = 0;  // 0: VK_EXT_external_memory_host not available
  uint32_t memoryType_ = 0;
  uint64_t heapMiB_ = 0;         // size of memoryType_'s heap
  uint64_t heapBytes_ = 0;
  uint64_t maxAllocationBytes_ = ~uint64_t(0);
  uint64_t maxBufferBytes_ = ~uint64_t(0);
  bool validation_ = false;
  bool debugUtils_ = false;
};

}  // namespace ember::vkx
