// The voxel pool in pages (render/voxel_pages.h): a grid spread over many pages
// (a test hook caps a page at a few blocks) renders bit-identically to the same
// grid in one page, for every storage, filter and a scattering technique, so
// the page arithmetic of every lookup (tracking, line integral, next events)
// is exercised on small volumes; a volume past one binding's 128 MiB is
// rendered by the CLI test Faults.VolumePastOneStorageBufferRenders.
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "shared/brick_layout.h"
#include "support/gpu_fixture.h"
#include "volume/bricks/brick_grid.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

BrickGrid blob(uint32_t storage) {
  return buildBrickGrid(makeVolumeField(glm::ivec3(40), [](glm::ivec3 v) {
    float r = glm::length(glm::vec3(v) - 19.5f);
    float d = r < 19 ? 12.0f * (1 - r / 19) * (1.0f + 0.5f * std::sin(0.7f * float(v.x))) : 0.0f;
    return glm::vec4(d, 0.5f * d, 0.2f * d, 0.1f * d);
  }, glm::scale(glm::mat4(1.0f), glm::vec3(0.05f))), storage);
}

// A small FNEE film of the blob: its walks read every lookup kind, its emission sampling the alias table.
RenderSettings fneeSettings(uint32_t filter = EMBER_FILTER_TRILINEAR) {
  RenderSettings s;
  s.width = 20;
  s.height = 16;
  s.camera.position = {1.0f, 1.1f, 4.0f};
  s.camera.lookAt = {1.0f, 1.0f, 1.0f};
  s.filter = filter;
  s.estimator = EMBER_ESTIMATOR_COMBINED;
  s.albedo = glm::vec3(0.5f);
  s.technique = EMBER_TECHNIQUE_FNEE;
  s.maxDepth = 3;
  return s;
}

std::vector<gpu::FilmPixel> render(const BrickGrid& g, RenderSettings s, uint64_t pageBlocks, size_t* pages) {
  s.voxelPageBlocks = pageBlocks;
  Renderer r(test::gpuContext(), g, s);
  r.renderSamples(0, 4);
  *pages = r.voxelPageCount();
  EXPECT_EQ(r.totals().nonFinite, 0u);
  return r.film();
}

}  // namespace

TEST_F(GpuTest, ManyVoxelPagesRenderTheSameImageAsOne) {
  for (uint32_t storage : {uint32_t(EMBER_STORAGE_FLOAT), uint32_t(EMBER_STORAGE_U16), uint32_t(EMBER_STORAGE_U8)}) {
    BrickGrid g = blob(storage);
    ASSERT_GT(g.stats.bricksWithVoxels, 8u);
    for (uint32_t filter : {uint32_t(EMBER_FILTER_TRILINEAR), uint32_t(EMBER_FILTER_NEAREST)}) {
      RenderSettings s = fneeSettings(filter);
      size_t onePage = 0, manyPages = 0;
      auto a = render(g, s, 0, &onePage), b = render(g, s, 3, &manyPages);  // 3: pages of 2 blocks
      EXPECT_EQ(onePage, 1u);
      EXPECT_EQ(manyPages, (g.voxels.blocks() + 1) / 2);
      ASSERT_EQ(a.size(), b.size());
      EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(gpu::FilmPixel)), 0)
          << "storage " << storage << ", filter " << filter << ": " << manyPages << " pages";
      double sum = 0;
      for (const auto& p : a) sum += p.sum[0];
      EXPECT_GT(sum, 0.0);
    }
  }
}

// The brick headers and the emission alias table in pages too (render/voxel_pages.h,
// DevicePages): spread over pages of two entries, the same film bit for bit,
// with FNEE, whose emission sampling reads the alias table and whose walks read
// the headers of every brick they cross.
TEST_F(GpuTest, ManyHeaderAndAliasPagesRenderTheSameImageAsOne) {
  BrickGrid g = blob(EMBER_STORAGE_FLOAT);
  ASSERT_GT(g.emission.size(), 8u);
  RenderSettings s = fneeSettings();
  auto render = [&](uint64_t entries, size_t& headerPages, size_t& emissionPages) {
    s.tablePageEntries = entries;
    Renderer r(test::gpuContext(), g, s);
    r.renderSamples(0, 4);
    headerPages = r.headerPageCount();
    emissionPages = r.emissionPageCount();
    EXPECT_EQ(r.totals().nonFinite, 0u);
    return r.film();
  };
  size_t h1 = 0, e1 = 0, hn = 0, en = 0;
  auto a = render(0, h1, e1), b = render(3, hn, en);  // 3: pages of 2 entries
  EXPECT_EQ(h1, 1u);
  EXPECT_EQ(e1, 1u);
  EXPECT_EQ(hn, (g.table.headers.size() + 1) / 2);
  EXPECT_EQ(en, (g.emission.size() + 1) / 2);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(gpu::FilmPixel)), 0) << hn << " header pages, " << en << " alias pages";
  double sum = 0;
  for (const auto& p : a) sum += p.sum[0];
  EXPECT_GT(sum, 0.0);
}
