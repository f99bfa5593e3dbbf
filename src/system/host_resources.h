// What the host lets this process use, asked of the operating system: the
// cgroup memory limit (a container, a farm's job limit), the memory left
// under it, and a folder's free disk. Read by the volume loader's refusals
// and by the Vulkan context (lavapipe allocates host memory and reports the
// machine's RAM as its heap even where a cgroup allows less).
#pragma once
#include <cstdint>
#include <filesystem>

namespace ember {

// The process's cgroup memory limit (v1 memory.limit_in_bytes or v2
// memory.max, the tightest along its cgroup path); 0 when there is none.
uint64_t processMemoryLimitBytes();

// What this process may still hold: its cgroup limit (or the machine's RAM)
// less what it holds now (resident pages).
uint64_t memoryLeftBytes();

// Free bytes for an unprivileged writer in `dir` (its nearest existing parent
// when it does not exist yet); UINT64_MAX when that cannot be asked.
uint64_t diskFreeBytes(const std::filesystem::path& dir);

}  // namespace ember
