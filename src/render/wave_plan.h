// How a film is cut for the device: film storage in chunks (each one storage
// buffer), waves of path slots sized by the device's limits and memory (not by
// the film), and what it all costs in memory. The sample stream does not
// depend on the plan (shared/gpu_types.h PushConstants), so neither does the image.
#pragma once
#include <cstdint>
#include <string>

namespace ember {

struct RenderSettings;

// What bounds the plan, from the device (vkx::Context) or given by a test.
struct DeviceLimits {
  uint64_t maxBufferBytes = 128ull << 20;         // one storage buffer, bound whole
  uint64_t maxDispatchInvocations = 65535ull * 64; // one 1D dispatch
  uint64_t heapBytes = 0;                          // device memory (lavapipe: RAM); 0: unknown, not checked
};

struct WavePlan {
  uint32_t filmPixels = 0;     // pixels of the film rectangle
  uint32_t chunkPixels = 0;    // film pixels per film chunk buffer (the last may hold fewer)
  uint32_t chunks = 0;
  uint32_t rangePixels = 0;    // film pixels of one wave at most (inside one chunk)
  uint32_t pathSlots = 0;      // path slots allocated (0 for the megakernel, which keeps paths in registers)
  uint32_t samplesPerWave = 1; // samples of each pixel a wave holds when the film fits one wave range
  // Bytes the render holds: on the device, and on the host for readback and
  // checkpoints (the film copy written to OUT.film, the image's means and errors).
  uint64_t filmBytes = 0, pathBytes = 0, pathListBytes = 0, sceneBytes = 0, hostBytes = 0;
  uint64_t deviceBytes() const { return filmBytes + pathBytes + pathListBytes + sceneBytes; }
  uint64_t totalBytes() const { return deviceBytes() + hostBytes; }
};

// `sceneBytes`: the brick grid, emission and environment tables the render uploads.
WavePlan planWaves(const RenderSettings& settings, const DeviceLimits& limits, uint64_t sceneBytes);

// One line per figure ("film sums 2.00 GiB in 1 chunks of ..."), for `info` and errors.
std::string describeMemory(const WavePlan& plan);

}  // namespace ember
