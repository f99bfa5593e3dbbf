// ember bench SCENE.json: the machine's limit for the work a renderer step is
// made of (issue 14, "know the limit"). Bare kernels (shaders/lib/bench.glsl)
// on the scene's own brick grid and device: the brick DDA, trilinear lookups
// through the bricks and from the same field as a dense array (4 channels and
// sigma_t alone), delta tracking without emission; then the renderer on the
// same scene, its steps per second as a fraction of those rates.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <iostream>
#include <memory>
#include <vector>

#include "cli/commands.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "shared/bindings.h"
#include "volume/bricks/brick_grid.h"
#include "volume/vdb/vdb_loader.h"
#include "volume/loading/volume_loading.h"
#include "vk/compute_passes.h"
#include "vk/context.h"

namespace ember::cli {
namespace {

struct BenchArgs {
  std::string scene, device;
  uint32_t lanes = 1u << 16, ops = 512, repeats = 3, spp = 2;
  int64_t width = 128, height = 128;
};

vkx::Buffer upload(const vkx::Context& ctx, const void* data, size_t bytes, const char* name) {
  vkx::Buffer b = ctx.createStorageBuffer(std::max<size_t>(bytes, 16), name);
  if (bytes) std::memcpy(b.mapped, data, bytes);
  return b;
}

double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

// The grid's voxels as one dense float4 array over the table (x fastest), as
// the shaders' local index space numbers them; empty when it would not fit a buffer.
std::vector<glm::vec4> denseField(const BrickGrid& g, uint64_t limitBytes) {
  const glm::uvec3 n = g.info.brick_dims * uint32_t(EMBER_BRICK_SIZE);
  const uint64_t count = uint64_t(n.x) * n.y * n.z;
  if (count * sizeof(glm::vec4) > limitBytes) return {};
  std::vector<glm::vec4> out(count);
  for (uint32_t z = 0; z < n.z; ++z)
    for (uint32_t y = 0; y < n.y; ++y)
      for (uint32_t x = 0; x < n.x; ++x) out[x + n.x * (y + uint64_t(n.y) * z)] = g.voxel(glm::ivec3(x, y, z));
  return out;
}

void run(const BenchArgs& a) {
  Scene scene = loadScene(a.scene);
  overrideFilmSize(scene, "command line", a.width, a.height);
  auto warn = [](const std::string& m) { std::cerr << "ember: warning: " << m << "\n"; };
  resolveGridNames(scene.volume);
  VolumeField field = loadVolumeField(scene.volume, warn);
  BrickGrid grid = buildBrickGrid(field, scene.volume.storage);
  auto environment = loadEnvironment(scene.path, scene.environment, warn);

  vkx::ContextOptions co;
  co.device = a.device;
  co.allowOldDriver = true;
  vkx::Context ctx(co);
  std::cout << fmt::format("device: {} ({}); {} lanes x {} operations, median of {}\n", ctx.deviceName(), ctx.driverInfo(),
                           a.lanes, a.ops, a.repeats);
  std::cout << fmt::format("grid: {} bricks ({} stored), {} storage, {} filter\n", grid.stats.bricksTotal,
                           grid.stats.bricksWithVoxels, storageName(grid.storage), filterName(scene.volume.filter));

  gpu::FrameConstants fc{};
  fc.grid = grid.info;
  fc.seed = 1;
  fc.max_steps = 1u << 30;
  fc.voxel_page_shift = voxelPageShift(ctx, grid.storage);
  VoxelPages pages = uploadVoxelPages(ctx, grid, fc.voxel_page_shift);
  const std::vector<glm::vec4> dense = denseField(grid, ctx.maxStorageBufferBytes());
  DeviceBrickTable table = uploadBrickTable(ctx, grid.table, grid.emission);
  if (table.paged()) fc.effects |= EMBER_EFFECT_PAGED_TABLES;
  std::array<vkx::Buffer, EMBER_BINDING_COUNT> b;
  b[EMBER_BINDING_FRAME] = upload(ctx, &fc, sizeof(fc), "frame");
  b[EMBER_BINDING_BRICK_HEADERS] = std::move(table.address);
  b[EMBER_BINDING_BRICK_VOXELS] = std::move(pages.table);
  b[EMBER_BINDING_RAYS] = ctx.createStorageBuffer(uint64_t(a.lanes) * sizeof(gpu::PathState), "paths");
  b[EMBER_BINDING_FILM] = ctx.createStorageBuffer(64, "film");
  b[EMBER_BINDING_COUNTERS] = ctx.createStorageBuffer(64, "counters");
  b[EMBER_BINDING_PATH_LIST] = upload(ctx, dense.data(), dense.size() * sizeof(glm::vec4), "dense");
  b[EMBER_BINDING_EMISSION] = std::move(table.emission.table);
  b[EMBER_BINDING_ENVIRONMENT_TEXELS] = ctx.createStorageBuffer(64, "environmentTexels");
  b[EMBER_BINDING_ENVIRONMENT_ALIAS] = ctx.createStorageBuffer(64, "environmentAlias");
  std::array<const vkx::Buffer*, EMBER_BINDING_COUNT> bound{};
  for (uint32_t k = 0; k < EMBER_BINDING_COUNT; ++k) bound[k] = &b[k];
  vkx::ComputePasses passes(ctx, bound);
  vkx::SpecConstants spec;
  spec.filter = scene.volume.filter;
  spec.storage = grid.storage;

  // Operations per second of one kernel: the median of `repeats` timed dispatches after a warm-up.
  auto rate = [&](const char* kernel) {
    auto dispatch = [&](uint32_t lanes, uint32_t ops) {
      gpu::PushConstants push{};
      push.path_count = lanes;
      push.sample_index = ops;
      ctx.submitAndWait([&](vk::CommandBuffer cb) {
        passes.dispatch(cb, kernel, spec, push, lanes);
        vkx::ComputePasses::hostBarrier(cb);
      });
    };
    dispatch(256, 8);  // pipeline creation and first touch
    std::vector<double> rates;
    for (uint32_t r = 0; r < a.repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      dispatch(a.lanes, a.ops);
      const double s = seconds(t0);
      const gpu::PathState* p = b[EMBER_BINDING_RAYS].as<gpu::PathState>();
      uint64_t done = 0;
      for (uint32_t i = 0; i < a.lanes; ++i) done += p[i].steps;
      rates.push_back(double(done) / s);
    }
    std::sort(rates.begin(), rates.end());
    return rates[rates.size() / 2];
  };

  const double dda = rate("bench_dda"), lookup = rate("bench_lookup"), sigma = rate("bench_sigma");
  const double tracking = rate("bench_tracking");
  std::cout << fmt::format("  brick DDA:                         {:8.1f} M bricks/s\n", dda * 1e-6);
  std::cout << fmt::format("  trilinear 4-channel, bricks:       {:8.1f} M lookups/s\n", lookup * 1e-6);
  std::cout << fmt::format("  trilinear sigma_t, bricks:         {:8.1f} M lookups/s\n", sigma * 1e-6);
  if (!dense.empty()) {
    const double denseLookup = rate("bench_dense_lookup"), denseSigma = rate("bench_dense_sigma");
    std::cout << fmt::format("  trilinear 4-channel, dense array:  {:8.1f} M lookups/s (bricks at {:.0f}% of it)\n",
                             denseLookup * 1e-6, 100.0 * lookup / denseLookup);
    std::cout << fmt::format("  trilinear sigma_t, dense array:    {:8.1f} M lookups/s (bricks at {:.0f}% of it)\n",
                             denseSigma * 1e-6, 100.0 * sigma / denseSigma);
  } else {
    std::cout << "  dense array: the table's box does not fit one storage buffer; skipped\n";
  }
  std::cout << fmt::format("  delta tracking (no emission):      {:8.1f} M steps/s\n", tracking * 1e-6);

  // The renderer on the same scene and grid: its steps per second against the bare rates.
  RenderSettings rs = settingsFromScene(scene, environment);
  rs.velocity = loadVelocity(scene.volume, grid, field.temperatureRefine, scene.camera.shutter, warn).cells;
  Renderer renderer(ctx, grid, rs);
  renderer.renderSamples(0, 1);  // warm-up
  renderer.clearFilm();
  const auto t0 = std::chrono::steady_clock::now();
  renderer.renderSamples(0, a.spp);
  const double s = seconds(t0);
  const FilmTotals t = renderer.totals();
  const double steps = double(t.steps) / s;
  std::cout << fmt::format("renderer ({}, {}x{}, {} spp): {:.1f} M steps/s, {:.1f} steps/sample, {:.3f} M samples/s\n",
                           estimatorName(rs.estimator), rs.width, rs.height, a.spp, steps * 1e-6,
                           double(t.steps) / double(std::max<uint64_t>(1, t.samples)), double(t.samples) / s * 1e-6);
  std::cout << fmt::format("  = {:.0f}% of the 4-channel lookup rate, {:.0f}% of the tracking rate\n", 100.0 * steps / lookup,
                           100.0 * steps / tracking);
}

}  // namespace

void addBenchCommand(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* c = app.add_subcommand("bench", "Bare kernels of a renderer step on a scene's grid, and the renderer against them");
  c->add_option("scene", a->scene, "Scene file (JSON)")->required();
  c->add_option("--device", a->device, "Vulkan device index or name");
  c->add_option("--lanes", a->lanes, "Invocations per kernel (default 65536)")->check(CLI::Range(1u, 1u << 24));
  c->add_option("--ops", a->ops, "Operations per invocation (default 512)")->check(CLI::Range(1u, 1u << 20));
  c->add_option("--repeats", a->repeats, "Timed dispatches per kernel; the median is reported (default 3)")
      ->check(CLI::Range(1u, 100u));
  c->add_option("--spp", a->spp, "Samples per pixel of the renderer's timed run (default 2)")->check(CLI::Range(1u, 1u << 16));
  c->add_option("--width", a->width, "Film width of the renderer's run (default 128)");
  c->add_option("--height", a->height, "Film height of the renderer's run (default 128)");
  c->callback([a] { run(*a); });
}

}  // namespace ember::cli
