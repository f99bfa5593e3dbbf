// Production film sizes (issue 12): 1080p, 4K and 8K films render in chunks
// and waves of pixel ranges, and every pixel gets the same samples as in a crop
// of the image or at any other wave size, kernel or chunking: bit for bit.
// Peak memory is reported next to what the wave plan states.
#include <sys/resource.h>

#include <chrono>
#include <cstring>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include "support/gpu_fixture.h"
#include "volume/bricks/brick_grid.h"
#include "volume/bricks/volume_field.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

// A small scattering, emitting blob seen from afar: it covers a few thousand
// pixels of any film, so most camera rays miss the grid and a big film stays cheap.
BrickGrid blob() {
  return buildBrickGrid(makeVolumeField(glm::ivec3(16), [](glm::ivec3 v) {
    float r = glm::length(glm::vec3(v) - 7.5f);
    float d = r < 7 ? 30.0f * (1 - r / 7) : 0.0f;
    return glm::vec4(d, 0.5f * d, 0.2f * d, 0.1f * d);
  }, glm::scale(glm::mat4(1.0f), glm::vec3(0.1f))), EMBER_STORAGE_U16);
}

RenderSettings film(uint32_t w, uint32_t h) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.camera.position = {0.8f, 0.8f, 40.0f};  // the blob spans about 12% of the image height
  s.camera.lookAt = {0.8f, 0.8f, 0.8f};
  s.camera.fovDeg = 20.0f;
  s.estimator = EMBER_ESTIMATOR_COMBINED;
  s.albedo = glm::vec3(0.6f);  // scattering: compaction and the per-path passes over pixel ranges
  s.maxDepth = 3;
  s.seed = 11;
  return s;
}

double peakRssGiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / double(1 << 20);  // KiB -> GiB
}

// The pixels of `crop` (rendered with settings.crop = rect) equal those of the whole-image film.
void expectCropEqual(const std::vector<gpu::FilmPixel>& whole, uint32_t width, const std::vector<gpu::FilmPixel>& crop,
                     const FilmRect& rect) {
  ASSERT_EQ(crop.size(), size_t(rect.width) * rect.height);
  double lit = 0;
  for (uint32_t y = 0; y < rect.height; ++y) {
    const gpu::FilmPixel* a = &whole[size_t(rect.y + y) * width + rect.x];
    const gpu::FilmPixel* b = &crop[size_t(y) * rect.width];
    ASSERT_EQ(std::memcmp(a, b, rect.width * sizeof(gpu::FilmPixel)), 0) << "crop row " << y;
    for (uint32_t x = 0; x < rect.width; ++x) lit += b[x].sum[0];
  }
  EXPECT_GT(lit, 0.0) << "the crop should see the blob";
}

bool sameFilm(const std::vector<gpu::FilmPixel>& a, const std::vector<gpu::FilmPixel>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(gpu::FilmPixel)) == 0;
}

template <class F>
double seconds(F&& f) {
  auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST_F(GpuTest, FullHdFilmDoesNotDependOnWavesChunksOrKernel) {
  BrickGrid g = blob();
  RenderSettings s = film(1920, 1080);
  Renderer standard(test::gpuContext(), g, s);
  double t = seconds([&] { standard.renderSamples(0, 1); });
  EXPECT_GT(standard.plan().chunks, 0u);
  const std::vector<gpu::FilmPixel> reference = standard.film();
  RecordProperty("peak_rss_gib_1080p", fmt::format("{:.2f}", peakRssGiB()));
  std::cout << fmt::format("1080p, 1 spp: {:.1f} s; {}; peak RSS {:.2f} GiB\n", t, describeMemory(standard.plan()), peakRssGiB());

  // Smaller waves whose pixel ranges do not divide the film, and small film
  // chunks: many chunks, ranges cut at chunk ends.
  s.wavePaths = 50021;
  s.filmChunkPixels = 300007;
  Renderer chunked(test::gpuContext(), g, s);
  EXPECT_EQ(chunked.plan().chunks, 7u);
  EXPECT_EQ(chunked.plan().rangePixels, 50021u);
  chunked.renderSamples(0, 1);
  EXPECT_TRUE(sameFilm(chunked.film(), reference)) << "smaller waves and chunks";

  s.megakernel = true;
  Renderer fused(test::gpuContext(), g, s);
  fused.renderSamples(0, 1);
  EXPECT_TRUE(sameFilm(fused.film(), reference)) << "megakernel, chunked";
  // A crop on the blob, its edges off the wave and chunk boundaries.
  s = film(1920, 1080);
  s.crop = FilmRect{900, 480, 123, 97};
  Renderer crop(test::gpuContext(), g, s);
  crop.renderSamples(0, 1);
  expectCropEqual(reference, 1920, crop.film(), s.crop);
}

TEST_F(GpuTest, FourKAndEightKFilmsEqualTheirCrops) {
  BrickGrid g = blob();
  for (auto [w, h] : {std::pair{3840u, 2160u}, {7680u, 4320u}}) {
    SCOPED_TRACE(::testing::Message() << w << "x" << h);
    RenderSettings s = film(w, h);
    std::vector<gpu::FilmPixel> whole;
    {
      Renderer r(test::gpuContext(), g, s);
      double t = seconds([&] { r.renderSamples(0, 1); });
      EXPECT_GT(r.plan().chunks, w == 7680u ? 15u : 3u);
      whole = r.film();
      std::cout << fmt::format("{}x{}, 1 spp: {:.1f} s; {}; peak RSS {:.2f} GiB\n", w, h, t, describeMemory(r.plan()),
                               peakRssGiB());
      RecordProperty(fmt::format("peak_rss_gib_{}x{}", w, h), fmt::format("{:.2f}", peakRssGiB()));
    }
    // The blob's centre, and a crop that ends at the image's right and bottom edges.
    s.crop = FilmRect{w / 2 - 100, h / 2 - 60, 200, 120};
    Renderer centre(test::gpuContext(), g, s);
    centre.renderSamples(0, 1);
    expectCropEqual(whole, w, centre.film(), s.crop);
    s.crop = FilmRect{w - 37, h - 5, 37, 5};
    Renderer corner(test::gpuContext(), g, s);
    corner.renderSamples(0, 1);
    std::vector<gpu::FilmPixel> c = corner.film();
    for (uint32_t y = 0; y < 5; ++y)
      ASSERT_EQ(std::memcmp(&whole[size_t(h - 5 + y) * w + (w - 37)], &c[size_t(y) * 37], 37 * sizeof(gpu::FilmPixel)), 0);
  }
}

// Adaptive sampling renders some pixels only (Renderer::renderPixelSamples):
// each listed pixel gets exactly the samples a uniform render gives it, over
// film chunks and waves and with either kernel; the others get none.
TEST_F(GpuTest, PixelListsGiveEachPixelTheSamplesOfTheUniformRender) {
  BrickGrid g = blob();
  for (bool mega : {false, true}) {
    RenderSettings s = film(96, 64);
    s.camera.fovDeg = 1.5f;  // the blob fills the film
    s.megakernel = mega;
    s.filmChunkPixels = 2500;  // lists cross chunks
    s.wavePaths = 4096;        // and are cut into waves
    Renderer uniform(test::gpuContext(), g, s), listed(test::gpuContext(), g, s);
    uniform.clearFilm();
    uniform.renderSamples(0, 6);
    std::vector<uint32_t> even, odd, all;
    for (uint32_t p = 0; p < 96 * 64; ++p) (p % 2 ? odd : even).push_back(p), all.push_back(p);
    listed.clearFilm();
    listed.renderPixelSamples(even, 0, 6);
    listed.renderPixelSamples(odd, 0, 2);
    listed.renderPixelSamples(odd, 2, 4);
    EXPECT_TRUE(sameFilm(uniform.film(), listed.film())) << (mega ? "megakernel" : "wavefront");
    // Only the listed pixels hold samples.
    listed.clearFilm();
    listed.renderPixelSamples(odd, 0, 6);
    const auto part = listed.film(), whole = uniform.film();
    for (uint32_t p = 0; p < part.size(); ++p) {
      if (p % 2) ASSERT_EQ(std::memcmp(&part[p], &whole[p], sizeof(gpu::FilmPixel)), 0) << "pixel " << p;
      else ASSERT_EQ(part[p].samples, 0.0) << "pixel " << p;
    }
  }
  EXPECT_THROW(Renderer(test::gpuContext(), g, film(8, 8)).renderPixelSamples({3, 2}, 0, 1), std::logic_error);
}
