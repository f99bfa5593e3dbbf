// What memory this process may use on the host: a CPU Vulkan device (lavapipe)
// allocates there, and reports the machine's RAM as its heap even where a
// cgroup (a container, a farm's job limit) allows less.
#pragma once
#include <cstdint>

namespace ember::vkx {

// The process's cgroup memory limit (v1 memory.limit_in_bytes or v2
// memory.max, the tightest along its cgroup path); 0 when there is none.
uint64_t processMemoryLimitBytes();

}  // namespace ember::vkx
