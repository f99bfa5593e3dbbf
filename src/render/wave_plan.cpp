#include "render/wave_plan.h"

#include <algorithm>

#include <fmt/format.h>

#include "render/renderer.h"
#include "shared/gpu_types.h"

namespace ember {

WavePlan planWaves(const RenderSettings& s, const DeviceLimits& limits, uint64_t sceneBytes) {
  WavePlan p;
  const FilmRect film = s.filmRect();
  p.filmPixels = film.width * film.height;
  const uint64_t maxDispatch = std::max<uint64_t>(EMBER_WORKGROUP_SIZE, limits.maxDispatchInvocations);
  uint64_t chunk = std::max<uint64_t>(1, limits.maxBufferBytes / sizeof(gpu::FilmPixel));
  if (s.filmChunkPixels > 0) chunk = std::min<uint64_t>(chunk, s.filmChunkPixels);
  p.chunkPixels = uint32_t(std::min<uint64_t>(chunk, p.filmPixels));
  p.chunks = (p.filmPixels + p.chunkPixels - 1) / p.chunkPixels;
  if (s.megakernel) {
    // One invocation per film pixel and one sample per wave; no path buffers.
    p.rangePixels = uint32_t(std::min<uint64_t>(p.chunkPixels, maxDispatch));
    p.samplesPerWave = 1;
  } else {
    // Path slots: what the settings aim for, within one storage buffer of
    // paths, one of path indices and one dispatch.
    uint64_t slots = std::min<uint64_t>(s.wavePaths, limits.maxBufferBytes / sizeof(gpu::PathState));
    slots = std::min<uint64_t>(slots, (limits.maxBufferBytes - sizeof(gpu::PathListHeader)) / 4);
    slots = std::max<uint64_t>(1, std::min(slots, maxDispatch));
    p.rangePixels = uint32_t(std::min<uint64_t>(p.chunkPixels, slots));
    p.samplesPerWave = uint32_t(std::max<uint64_t>(1, slots / p.rangePixels));
    p.pathSlots = p.rangePixels * p.samplesPerWave;
    p.pathBytes = uint64_t(p.pathSlots) * sizeof(gpu::PathState);
    p.pathListBytes = sizeof(gpu::PathListHeader) + uint64_t(p.pathSlots) * 4;
  }
  p.filmBytes = uint64_t(p.filmPixels) * sizeof(gpu::FilmPixel);
  p.sceneBytes = sceneBytes;
  // readImage's means and errors (2 x 3 floats a pixel) and the film copy a checkpoint writes.
  p.hostBytes = uint64_t(p.filmPixels) * (6 * sizeof(float)) + p.filmBytes;
  return p;
}

std::string describeMemory(const WavePlan& p) {
  auto size = [](uint64_t b) {
    return b >= (1ull << 30) ? fmt::format("{:.2f} GiB", double(b) / double(1ull << 30))
                             : fmt::format("{:.1f} MiB", double(b) / double(1ull << 20));
  };
  std::string s = fmt::format("film sums {} ({} pixels in {} chunk{} of up to {} pixels)", size(p.filmBytes), p.filmPixels,
                              p.chunks, p.chunks == 1 ? "" : "s", p.chunkPixels);
  if (p.pathSlots)
    s += fmt::format("; paths {} ({} slots a wave: {} pixels x {} samples)", size(p.pathBytes + p.pathListBytes), p.pathSlots,
                     p.rangePixels, p.samplesPerWave);
  else
    s += fmt::format("; no path buffers (megakernel, {} pixels a wave)", p.rangePixels);
  s += fmt::format("; scene data {}; host copies {}; total {}", size(p.sceneBytes), size(p.hostBytes), size(p.totalBytes()));
  return s;
}

}  // namespace ember
