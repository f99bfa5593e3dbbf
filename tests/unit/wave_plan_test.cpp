// The wave plan (render/wave_plan.h): production films fit the device's limits
// (lavapipe's: 128 MiB a storage buffer, 65535 workgroups a dispatch) by
// chunking the film and cutting waves into pixel ranges, and the memory it
// states adds up.
#include <gtest/gtest.h>

#include "render/renderer.h"
#include "render/wave_plan.h"

using namespace ember;

namespace {

DeviceLimits lavapipe() {
  DeviceLimits l;
  l.maxBufferBytes = 128ull << 20;
  l.maxDispatchInvocations = 65535ull * 64;
  l.heapBytes = 24ull << 30;
  return l;
}

RenderSettings film(uint32_t w, uint32_t h) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.albedo = glm::vec3(0.5f);  // scattering: the path buffers matter
  return s;
}

void expectWithinLimits(const WavePlan& p, const DeviceLimits& l) {
  EXPECT_LE(uint64_t(p.chunkPixels) * sizeof(gpu::FilmPixel), l.maxBufferBytes);
  EXPECT_LE(p.pathBytes, l.maxBufferBytes);
  EXPECT_LE(p.pathListBytes, l.maxBufferBytes);
  EXPECT_LE(p.pathSlots, l.maxDispatchInvocations);
  EXPECT_LE(p.rangePixels, p.chunkPixels);
  EXPECT_GE(uint64_t(p.chunks) * p.chunkPixels, p.filmPixels);
  EXPECT_LT(uint64_t(p.chunks - 1) * p.chunkPixels, p.filmPixels);
}

}  // namespace

TEST(WavePlan, ProductionFilmsFitLavapipesLimits) {
  for (auto [w, h] : {std::pair{1920u, 1080u}, {3840u, 2160u}, {7680u, 4320u}}) {
    for (bool megakernel : {false, true}) {
      RenderSettings s = film(w, h);
      s.megakernel = megakernel;
      for (uint32_t wavePaths : {1u << 16, 1u << 30}) {
        s.wavePaths = wavePaths;
        WavePlan p = planWaves(s, lavapipe(), 1000);
        SCOPED_TRACE(::testing::Message() << w << "x" << h << " megakernel " << megakernel << " wave " << wavePaths);
        expectWithinLimits(p, lavapipe());
        EXPECT_EQ(p.filmPixels, w * h);
        EXPECT_EQ(p.filmBytes, uint64_t(w) * h * sizeof(gpu::FilmPixel));
        EXPECT_EQ(p.samplesPerWave, 1u);
        if (megakernel) EXPECT_EQ(p.pathSlots, 0u);
        // One sample a pixel: a wave's range lies in one film chunk.
        else EXPECT_EQ(p.pathSlots, std::min<uint64_t>({wavePaths, (128ull << 20) / sizeof(gpu::PathState), p.chunkPixels}));
        // Bytes from the struct sizes: 112 B of sums a pixel, 84 B a path slot and
        // 4 B of list after a 16-byte header, 24 B of image and 112 B of film copy a host pixel.
        const uint64_t pixels = uint64_t(w) * h, slots = p.pathSlots;
        const uint64_t paths = megakernel ? 0 : slots * sizeof(gpu::PathState) + 16 + slots * 4;
        const uint64_t film = sizeof(gpu::FilmPixel);
        EXPECT_EQ(p.totalBytes(), pixels * film + paths + 1000 + pixels * (24 + film));
      }
    }
  }
  // 8K: 3.5 GiB of film sums in chunks of one 128 MiB buffer each.
  WavePlan p8k = planWaves(film(7680, 4320), lavapipe(), 0);
  EXPECT_EQ(p8k.chunkPixels, (128u << 20) / sizeof(gpu::FilmPixel));
  EXPECT_EQ(p8k.chunks, (7680u * 4320u + p8k.chunkPixels - 1) / p8k.chunkPixels);
}

TEST(WavePlan, SmallFilmsHoldSeveralSamplesAWave) {
  RenderSettings s = film(24, 20);
  WavePlan p = planWaves(s, lavapipe(), 0);
  EXPECT_EQ(p.chunks, 1u);
  EXPECT_EQ(p.rangePixels, 480u);
  EXPECT_EQ(p.samplesPerWave, 65536u / 480u);
  EXPECT_EQ(p.pathSlots, p.samplesPerWave * 480u);
  // A crop plans its own pixels only.
  s.width = 7680;
  s.height = 4320;
  s.crop = FilmRect{100, 200, 24, 20};
  WavePlan c = planWaves(s, lavapipe(), 0);
  EXPECT_EQ(c.filmPixels, 480u);
  EXPECT_EQ(c.samplesPerWave, p.samplesPerWave);
}

TEST(WavePlan, TighterLimitsGiveMoreChunksAndSmallerWaves) {
  DeviceLimits l = lavapipe();
  l.maxBufferBytes = 1u << 20;  // 1 MiB buffers
  l.maxDispatchInvocations = 64u * 100;
  RenderSettings s = film(1920, 1080);
  WavePlan p = planWaves(s, l, 0);
  expectWithinLimits(p, l);
  EXPECT_EQ(p.chunkPixels, (1u << 20) / sizeof(gpu::FilmPixel));
  EXPECT_EQ(p.pathSlots, 6400u);
  s.filmChunkPixels = 1000;  // the tests' override is a further bound
  EXPECT_EQ(planWaves(s, l, 0).chunkPixels, 1000u);
}
