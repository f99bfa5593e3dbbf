#include "vk/context.h"
#include "system/host_resources.h"

#include <fmt/format.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <regex>
#include <stdexcept>

namespace ember::vkx {
namespace {

std::atomic<uint32_t> gValidationMessages{0};

VKAPI_ATTR VkBool32 VKAPI_CALL onValidationMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
  if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    ++gValidationMessages;
    std::cerr << "ember: Vulkan validation: " << (data->pMessage ? data->pMessage : "") << "\n";
  }
  return VK_FALSE;
}

std::atomic<uint32_t> gSubmits{0};

std::string formatBytes(double bytes) {
  return bytes >= (1 << 20) ? fmt::format("{:.1f} MiB", bytes / (1 << 20)) : fmt::format("{:.1f} KiB", bytes / 1024);
}

bool envFlag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::strcmp(v, "0") != 0;
}

bool hasLayer(const vk::raii::Context& ctx, const char* name) {
  for (const auto& l : ctx.enumerateInstanceLayerProperties())
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

bool hasInstanceExtension(const vk::raii::Context& ctx, const char* name) {
  for (const auto& e : ctx.enumerateInstanceExtensionProperties())
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

// Mesa's major version from driverInfo ("Mesa 25.0.7-2~bpo12+1 (LLVM 15.0.6)"), or -1.
int mesaMajor(const std::string& driverInfo) {
  std::smatch m;
  static const std::regex re("Mesa ([0-9]+)\\.");
  if (std::regex_search(driverInfo, m, re)) return std::stoi(m[1]);
  return -1;
}

}  // namespace

const InjectedFault& injectedFault() {
  static const InjectedFault fault = [] {
    InjectedFault f;
    if (const char* v = std::getenv("EMBER_TEST_FAULT")) {
      std::string s(v);
      size_t colon = s.find(':');
      f.kind = s.substr(0, colon);
      if (colon != std::string::npos) f.argument = s.substr(colon + 1);
    }
    return f;
  }();
  return fault;
}

uint32_t validationMessageCount() { return gValidationMessages.load(); }

Context::Context(const ContextOptions& options) {
  validation_ = options.validation || envFlag("EMBER_VALIDATION");
  std::vector<const char*> layers, extensions;
  if (validation_) {
    if (!hasLayer(context_, "VK_LAYER_KHRONOS_validation"))
      throw std::runtime_error("validation requested but VK_LAYER_KHRONOS_validation is not installed (vulkan-validationlayers)");
    layers.push_back("VK_LAYER_KHRONOS_validation");
  }
  debugUtils_ = hasInstanceExtension(context_, VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (debugUtils_) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);

  vk::ApplicationInfo app("ember", 1, "ember", 1, VK_API_VERSION_1_3);
  vk::InstanceCreateInfo ici({}, &app, layers, extensions);
  instance_ = vk::raii::Instance(context_, ici);
  if (validation_ && debugUtils_) {
    vk::DebugUtilsMessengerCreateInfoEXT mci(
        {},
        vk::DebugUtilsMessageSeverityFlagBitsEXT::eWarning | vk::DebugUtilsMessageSeverityFlagBitsEXT::eError,
        vk::DebugUtilsMessageTypeFlagBitsEXT::eGeneral | vk::DebugUtilsMessageTypeFlagBitsEXT::eValidation |
            vk::DebugUtilsMessageTypeFlagBitsEXT::ePerformance,
        &onValidationMessage);
    messenger_ = vk::raii::DebugUtilsMessengerEXT(instance_, mci);
  }

  vk::raii::PhysicalDevices devices(instance_);
  if (devices.empty()) throw std::runtime_error("no Vulkan device found (is mesa-vulkan-drivers installed?)");
  int chosen = -1;
  std::string available;
  for (size_t i = 0; i < devices.size(); ++i) {
    auto props = devices[i].getProperties2<vk::PhysicalDeviceProperties2, vk::PhysicalDeviceDriverProperties>();
    const auto& p = props.get<vk::PhysicalDeviceProperties2>().properties;
    const auto& drv = props.get<vk::PhysicalDeviceDriverProperties>();
    std::string name = p.deviceName.data();
    available += fmt::format("{}{}: {}", available.empty() ? "" : ", ", i, name);
    if (options.device.empty()) {
      if (chosen < 0 && drv.driverID == vk::DriverId::eMesaLlvmpipe) chosen = int(i);
    } else if (options.device == std::to_string(i) || name.find(options.device) != std::string::npos) {
      if (chosen < 0) chosen = int(i);
    }
  }
  if (chosen < 0 && options.device.empty()) chosen = 0;
  if (chosen < 0) throw std::runtime_error(fmt::format("--device {}: no such device (found: {})", options.device, available));
  physical_ = std::move(devices[size_t(chosen)]);

  auto props = physical_.getProperties2<vk::PhysicalDeviceProperties2, vk::PhysicalDeviceDriverProperties,
                                        vk::PhysicalDeviceVulkan11Properties, vk::PhysicalDeviceVulkan13Properties>();
  properties_ = props.get<vk::PhysicalDeviceProperties2>().properties;
  maxAllocationBytes_ = props.get<vk::PhysicalDeviceVulkan11Properties>().maxMemoryAllocationSize;
  maxBufferBytes_ = props.get<vk::PhysicalDeviceVulkan13Properties>().maxBufferSize;
  const auto& drv = props.get<vk::PhysicalDeviceDriverProperties>();
  deviceName_ = properties_.deviceName.data();
  driverInfo_ = drv.driverInfo.data();
  if (drv.driverID == vk::DriverId::eMesaLlvmpipe) {
    int major = mesaMajor(driverInfo_);
    if (major >= 0 && major < 24) {
      std::string msg = fmt::format(
          "lavapipe from {} silently truncates shader loops after ~65535 iterations and renders wrong images; "
          "install Mesa 24+ (scripts/install-deps.sh uses bookworm-backports)", driverInfo_);
      if (!options.allowOldDriver) throw std::runtime_error(msg + ", or pass --allow-old-driver");
      std::cerr << "ember: warning: " << msg << "\n";
    }
  }

  auto families = physical_.getQueueFamilyProperties();
  bool found = false;
  for (uint32_t i = 0; i < families.size(); ++i)
    if (families[i].queueFlags & vk::QueueFlagBits::eCompute) { queueFamily_ = i; found = true; break; }
  if (!found) throw std::runtime_error(deviceName_ + ": no compute queue");

  auto features = physical_.getFeatures2<vk::PhysicalDeviceFeatures2, vk::PhysicalDeviceVulkan12Features,
                                        vk::PhysicalDeviceVulkan13Features>();
  if (!features.get<vk::PhysicalDeviceVulkan13Features>().maintenance4)
    throw std::runtime_error(deviceName_ + ": maintenance4 (Vulkan 1.3) is required");
  if (!features.get<vk::PhysicalDeviceFeatures2>().features.shaderFloat64)
    throw std::runtime_error(deviceName_ + ": shaderFloat64 is required (film accumulation in double)");
  if (!features.get<vk::PhysicalDeviceVulkan12Features>().scalarBlockLayout)
    throw std::runtime_error(deviceName_ + ": scalarBlockLayout is required");
  if (!features.get<vk::PhysicalDeviceVulkan12Features>().bufferDeviceAddress ||
      !features.get<vk::PhysicalDeviceFeatures2>().features.shaderInt64)
    throw std::runtime_error(deviceName_ + ": bufferDeviceAddress and shaderInt64 are required (voxel pages)");

  vk::StructureChain<vk::PhysicalDeviceFeatures2, vk::PhysicalDeviceVulkan12Features, vk::PhysicalDeviceVulkan13Features>
      enabled;
  // glslang emits LocalSizeId for Vulkan 1.3 targets, which needs maintenance4 (core in 1.3).
  enabled.get<vk::PhysicalDeviceVulkan13Features>().maintenance4 = VK_TRUE;
  enabled.get<vk::PhysicalDeviceFeatures2>().features.shaderFloat64 = VK_TRUE;
  enabled.get<vk::PhysicalDeviceVulkan12Features>().scalarBlockLayout = VK_TRUE;
  // Voxel pages are read by device address (render/voxel_pages.h): no 128 MiB binding limit.
  enabled.get<vk::PhysicalDeviceVulkan12Features>().bufferDeviceAddress = VK_TRUE;
  enabled.get<vk::PhysicalDeviceFeatures2>().features.shaderInt64 = VK_TRUE;
  // Host memory used in place as device memory (voxel pools in RAM or mapped
  // from a brick cache file: render/voxel_pages.h).
  std::vector<const char*> deviceExtensions;
  for (const auto& e : physical_.enumerateDeviceExtensionProperties())
    if (std::strcmp(e.extensionName, VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME) == 0) {
      deviceExtensions.push_back(VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME);
      auto hp = physical_.getProperties2<vk::PhysicalDeviceProperties2, vk::PhysicalDeviceExternalMemoryHostPropertiesEXT>();
      hostImportAlignment_ = hp.get<vk::PhysicalDeviceExternalMemoryHostPropertiesEXT>().minImportedHostPointerAlignment;
    }
  if (const char* off = std::getenv("EMBER_NO_HOST_IMPORT"); off && *off == '1') {  // the copying path, side by side
    deviceExtensions.clear();
    hostImportAlignment_ = 0;
  }
  float priority = 1.0f;
  vk::DeviceQueueCreateInfo qci({}, queueFamily_, 1, &priority);
  vk::DeviceCreateInfo dci({}, qci, {}, deviceExtensions, nullptr);
  dci.pNext = &enabled.get<vk::PhysicalDeviceFeatures2>();
  device_ = vk::raii::Device(physical_, dci);
  pipelineCache_ = std::make_unique<PipelineCache>(device_, properties_);
  queue_ = device_.getQueue(queueFamily_, 0);
  commandPool_ = vk::raii::CommandPool(device_, {vk::CommandPoolCreateFlagBits::eResetCommandBuffer, queueFamily_});

  // Host-visible coherent memory; on lavapipe the only kind and as fast as any.
  auto mem = physical_.getMemoryProperties();
  const auto want = vk::MemoryPropertyFlagBits::eHostVisible | vk::MemoryPropertyFlagBits::eHostCoherent;
  int best = -1;
  for (uint32_t i = 0; i < mem.memoryTypeCount; ++i) {
    auto f = mem.memoryTypes[i].propertyFlags;
    if ((f & want) != want) continue;
    if (best < 0 || (f & vk::MemoryPropertyFlagBits::eDeviceLocal)) best = int(i);
    if (f & vk::MemoryPropertyFlagBits::eDeviceLocal) break;
  }
  if (best < 0) throw std::runtime_error(deviceName_ + ": no host-visible coherent memory type");
  memoryType_ = uint32_t(best);
  heapBytes_ = uint64_t(mem.memoryHeaps[mem.memoryTypes[memoryType_].heapIndex].size);
  // A CPU device allocates host memory: a cgroup limit below its heap is the real one.
  const uint64_t hostLimit = processMemoryLimitBytes();
  if (properties_.deviceType == vk::PhysicalDeviceType::eCpu && hostLimit > 0) heapBytes_ = std::min(heapBytes_, hostLimit);
  heapMiB_ = heapBytes_ >> 20;
}

void Context::setDebugName(vk::ObjectType type, uint64_t handle, const char* name) const {
  if (!debugUtils_) return;
  vk::DebugUtilsObjectNameInfoEXT info(type, handle, name);
  device_.setDebugUtilsObjectNameEXT(info);
}

Buffer Context::createStorageBuffer(vk::DeviceSize size, const char* debugName) const {
  return createBuffer(size, debugName, false);
}

Buffer Context::createAddressedBuffer(vk::DeviceSize size, const char* debugName) const {
  return createBuffer(size, debugName, true);
}

Buffer Context::createBuffer(vk::DeviceSize size, const char* debugName, bool addressed) const {
  size = std::max<vk::DeviceSize>(size, 16);
  const uint64_t limit = addressed ? maxAddressedBufferBytes() : maxStorageBufferBytes();
  if (size > limit)
    throw std::runtime_error(fmt::format("{} needs {:.1f} MiB, above {}'s {} limit of {:.1f} MiB", debugName,
                                         double(size) / (1 << 20), deviceName_, addressed ? "allocation" : "storage buffer",
                                         double(limit) / (1 << 20)));
  Buffer b;
  b.size = size;
  vk::BufferUsageFlags usage = vk::BufferUsageFlagBits::eStorageBuffer | vk::BufferUsageFlagBits::eTransferSrc |
                               vk::BufferUsageFlagBits::eTransferDst | vk::BufferUsageFlagBits::eIndirectBuffer;
  if (addressed) usage |= vk::BufferUsageFlagBits::eShaderDeviceAddress;
  b.buffer = vk::raii::Buffer(device_, vk::BufferCreateInfo({}, size, usage));
  auto req = b.buffer.getMemoryRequirements();
  if (!(req.memoryTypeBits & (1u << memoryType_)))
    throw std::runtime_error(std::string(debugName) + ": buffer cannot use the host-visible memory type");
  try {
    if (injectedFault().kind == "out-of-device-memory" && injectedFault().argument == debugName)
      throw vk::OutOfDeviceMemoryError("vkAllocateMemory (EMBER_TEST_FAULT)");
    vk::MemoryAllocateFlagsInfo flags(vk::MemoryAllocateFlagBits::eDeviceAddress);
    vk::MemoryAllocateInfo ai(req.size, memoryType_);
    if (addressed) ai.pNext = &flags;
    b.memory = vk::raii::DeviceMemory(device_, ai);
  } catch (const vk::SystemError& e) {
    throw std::runtime_error(fmt::format("out of device memory: cannot allocate {} for {} on {} ({} MiB in its heap; {})",
                                         formatBytes(double(req.size)), debugName, deviceName_, heapMiB_, e.what()));
  }
  b.buffer.bindMemory(*b.memory, 0);
  b.mapped = b.memory.mapMemory(0, size);
  std::memset(b.mapped, 0, size);
  if (addressed) b.address = device_.getBufferAddress(vk::BufferDeviceAddressInfo(*b.buffer));
  setDebugName(vk::ObjectType::eBuffer, uint64_t(static_cast<VkBuffer>(*b.buffer)), debugName);
  return b;
}

Buffer Context::importHostBuffer(const void* host, vk::DeviceSize size, const char* debugName) const {
  if (!canImportHostMemory()) throw std::logic_error("importHostBuffer: the device cannot import host memory");
  const uint64_t a = hostImportAlignment_;
  if (reinterpret_cast<uintptr_t>(host) % a != 0 || size % a != 0)
    throw std::logic_error(fmt::format("importHostBuffer {}: address or size not aligned to {} bytes", debugName, a));
  if (size > maxAddressedBufferBytes())
    throw std::runtime_error(fmt::format("{} needs {:.1f} MiB, above {}'s allocation limit of {:.1f} MiB", debugName,
                                         double(size) / (1 << 20), deviceName_, double(maxAddressedBufferBytes()) / (1 << 20)));
  const auto handle = vk::ExternalMemoryHandleTypeFlagBits::eHostAllocationEXT;
  Buffer b;
  b.size = size;
  vk::ExternalMemoryBufferCreateInfo external(handle);
  vk::BufferCreateInfo bci({}, size, vk::BufferUsageFlagBits::eStorageBuffer | vk::BufferUsageFlagBits::eShaderDeviceAddress);
  bci.pNext = &external;
  b.buffer = vk::raii::Buffer(device_, bci);
  auto req = b.buffer.getMemoryRequirements();
  VkMemoryHostPointerPropertiesEXT hp{VK_STRUCTURE_TYPE_MEMORY_HOST_POINTER_PROPERTIES_EXT};
  auto getProps = reinterpret_cast<PFN_vkGetMemoryHostPointerPropertiesEXT>(device_.getProcAddr("vkGetMemoryHostPointerPropertiesEXT"));
  if (!getProps || getProps(*device_, VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT, host, &hp) != VK_SUCCESS)
    throw std::runtime_error(fmt::format("{}: {} cannot import this host memory", debugName, deviceName_));
  const uint32_t types = req.memoryTypeBits & hp.memoryTypeBits;
  if (!types) throw std::runtime_error(fmt::format("{}: no memory type of {} imports host memory for it", debugName, deviceName_));
  const uint32_t type = (types & (1u << memoryType_)) ? memoryType_ : uint32_t(__builtin_ctz(types));
  try {
    if (injectedFault().kind == "out-of-device-memory" && injectedFault().argument == debugName)
      throw vk::OutOfDeviceMemoryError("vkAllocateMemory (EMBER_TEST_FAULT)");
    vk::ImportMemoryHostPointerInfoEXT import(handle, const_cast<void*>(host));
    vk::MemoryAllocateFlagsInfo flags(vk::MemoryAllocateFlagBits::eDeviceAddress);
    flags.pNext = &import;
    vk::MemoryAllocateInfo ai(size, type);
    ai.pNext = &flags;
    b.memory = vk::raii::DeviceMemory(device_, ai);
  } catch (const vk::SystemError& e) {
    throw std::runtime_error(fmt::format("out of device memory: cannot allocate {} for {} on {} (importing host memory in place; {})",
                                         formatBytes(double(size)), debugName, deviceName_, e.what()));
  }
  b.buffer.bindMemory(*b.memory, 0);
  b.mapped = const_cast<void*>(host);
  b.address = device_.getBufferAddress(vk::BufferDeviceAddressInfo(*b.buffer));
  setDebugName(vk::ObjectType::eBuffer, uint64_t(static_cast<VkBuffer>(*b.buffer)), debugName);
  return b;
}

void Context::submitAndWait(const std::function<void(vk::CommandBuffer)>& record, double timeoutSeconds) const {
  vk::raii::CommandBuffers cbs(device_, {*commandPool_, vk::CommandBufferLevel::ePrimary, 1});
  vk::CommandBuffer cb = *cbs[0];
  cb.begin(vk::CommandBufferBeginInfo(vk::CommandBufferUsageFlagBits::eOneTimeSubmit));
  record(cb);
  cb.end();
  vk::raii::Fence fence(device_, vk::FenceCreateInfo());
  vk::SubmitInfo si({}, {}, cb);
  const uint32_t submit = ++gSubmits;
  try {
    if (injectedFault().kind == "device-lost" && std::to_string(submit) == injectedFault().argument)
      throw vk::DeviceLostError("vkQueueSubmit (EMBER_TEST_FAULT)");
    queue_.submit(si, *fence);
    auto r = device_.waitForFences(*fence, VK_TRUE, uint64_t(timeoutSeconds * 1e9));
    if (r == vk::Result::eTimeout)
      throw std::runtime_error(fmt::format("GPU work did not finish within {:.0f} s", timeoutSeconds));
  } catch (const vk::DeviceLostError& e) {
    throw DeviceLost(fmt::format("the Vulkan device {} was lost (driver crash, GPU reset or hang; {})", deviceName_, e.what()));
  }
}

}  // namespace ember::vkx
