// ember info SCENE.json: device, grids, brick statistics, memory, effects.
#include <fmt/format.h>
#include <tbb/task_arena.h>

#include <chrono>

#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/peak_memory.h"
#include "render/renderer.h"
#include "render/voxel_pages.h"
#include "shared/brick_layout.h"
#include "render/wave_plan.h"
#include "scene/effects.h"
#include "scene/scene.h"
#include "volume/bricks/brick_grid.h"
#include "volume/vdb/grid_names.h"
#include "volume/vdb/vdb_loader.h"
#include "volume/cache/brick_cache.h"
#include "volume/loading/volume_loading.h"
#include "vk/context.h"

namespace ember::cli {
namespace {

// What the scene's convention decided (docs/design.md, "Conventions"), one line each.
std::vector<std::string> describeConventions(const VolumeSpec& v) {
  std::vector<std::string> out;
  const char* who = v.convention == VolumeConvention::Blender ? " (Cycles 3.4)"
                    : v.convention == VolumeConvention::Pbrt   ? " (pbrt-v4's emission defaults)"
                                                               : " (OpenVDB's placement, ember's laws)";
  out.push_back(fmt::format("convention: {}{}; voxel i at {} x voxel size in every grid", conventionName(v.convention), who,
                            v.voxelPlacement == 0.0 ? std::string("i") : fmt::format("(i + {:g})", v.voxelPlacement)));
  const EmissionSpec& e = v.emission;
  if (e.mode == EmissionMode::Blackbody && e.law == BlackbodyLaw::Cycles)
    out.push_back(fmt::format("blackbody: Cycles' law, T = {:g} K x max(\"{}\", 0), intensity {:g}, tint [{:g}, {:g}, {:g}]{}; "
                              "baked per voxel (Cycles applies it to the interpolated T; "
                              "the lattice is refined to match, below); the fit's negative G (< 950 K) and B (< 1900 K) kept, as Cycles "
                              "keeps them",
                              e.temperatureScale, e.grid, e.blackbodyIntensity, e.tint.x, e.tint.y, e.tint.z,
                              e.scale != 1.0f ? fmt::format(", x scale {:g}", e.scale) : ""));
  else if (e.mode == EmissionMode::Blackbody && e.law == BlackbodyLaw::Pbrt)
    out.push_back(fmt::format("blackbody: pbrt-v4's law, Lescale {:g} x its peak-normalised blackbody of T = (\"{}\" - {:g}) x {:g} "
                              "where T > {:g} K, x sigma_a; baked per voxel (pbrt applies it to the interpolated T: the "
                              "lattice is refined to match, below)",
                              e.scale, e.grid, e.temperatureOffset, e.temperatureScale, e.temperatureCutoff));
  else if (e.mode == EmissionMode::Blackbody)
    out.push_back(fmt::format("blackbody: ember's law (Planck), luminance {:g} at {:g} K", e.scale, e.referenceKelvin));
  return out;
}


std::string mib(double bytes) { return fmt::format("{:.2f} MiB", bytes / (1 << 20)); }

struct InfoArgs {
  std::string scene, device, cache = "auto", cacheDir;
  int64_t width = -1, height = -1;  // -1: the scene's film
};

// What the render does with grid `name` of the file, and why a grid that a
// tool's name gives a role is left out.
std::string gridUse(const VolumeSpec& spec, const VolumeField& field, const std::string& name) {
  const EmissionSpec& em = spec.emission;
  if (name == field.densityGrid) return "used as volume.density_grid";
  if (name == field.emissionGrid)
    return em.mode == EmissionMode::Grid ? "used as volume.emission.grid" : "used as volume.emission.temperature_grid";
  switch (gridRoleOf(name)) {
    case GridRole::Temperature:
    case GridRole::Flame:
      if (em.mode == EmissionMode::None)
        return fmt::format("ignored: a {} grid, but the scene has no volume.emission (\"emission\": {{}} renders it)",
                           gridRoleName(gridRoleOf(name)));
      return fmt::format("ignored: emission comes from \"{}\"", field.emissionGrid);
    case GridRole::Velocity:
      return "a velocity grid: velocity blur reads it while camera.shutter is open (\"effects\" below says whether it is used)";
    default: return "ignored";
  }
}

void run(const InfoArgs& a) {
  const std::string& device = a.device;
  Scene scene = loadScene(a.scene);
  overrideFilmSize(scene, "command line", a.width, a.height);
  auto warn = [](const std::string& m) { std::cout << "warning: " << m << "\n"; };
  const std::vector<std::string> gridChoices = resolveGridNames(scene.volume);
  VolumeLoadOptions lo;
  lo.cache = parseBrickCacheMode(a.cache, "--cache");
  lo.cacheDir = a.cacheDir;
  lo.shutter = scene.camera.shutter;
  LoadedVolume loaded = loadVolume(scene.volume, lo, warn);
  const VolumeField& field = loaded.field;
  const BrickGrid& grid = loaded.grid;
  const double peakLoadMiB = peakMemoryMiB();
  auto environment = loadEnvironment(scene.path, scene.environment, warn);
  const BrickGridStats& s = grid.stats;

  vkx::ContextOptions co;
  co.device = device;
  co.allowOldDriver = true;
  vkx::Context ctx(co);
  std::cout << fmt::format("device: {} ({})\n", ctx.deviceName(), ctx.driverInfo());
  std::cout << fmt::format("volume: {} ({})\n", scene.volume.file.string(), mib(double(field.fileBytes)));
  for (auto& c : gridChoices) std::cout << "  " << c << "\n";
  for (auto& c : describeConventions(scene.volume)) std::cout << "  " << c << "\n";
  if (field.mappingError >= 0.0)
    std::cout << fmt::format("  blackbody per voxel: estimated {:.3g}% from the law of the interpolated temperature at the "
                             "VDB's voxels; {}\n",
                             100 * field.mappingError,
                             field.temperatureRefine > 1
                                 ? fmt::format("lattice refined {}x per axis (volume.temperature_refine): {:.3g}%",
                                               field.temperatureRefine, 100 * field.refinedMappingError)
                                 : "not refined (volume.temperature_refine)");
  for (auto& g : listVdbGrids(scene.volume.file)) {
    const std::string bounds = g.empty ? "empty" : fmt::format("bbox [{} {} {}]..[{} {} {}]", g.voxelMin.x, g.voxelMin.y,
                                                               g.voxelMin.z, g.voxelMax.x, g.voxelMax.y, g.voxelMax.z);
    const std::string use = gridUse(scene.volume, field, g.name);
    std::cout << fmt::format("  grid \"{}\" ({}, {}, voxel {:.4g}): {} active voxels, {} leaves, {}; {}\n", g.name, g.type,
                             g.gridClass, g.voxelSize, g.activeVoxels, g.leafNodes, bounds, use);
  }
  std::cout << fmt::format("bricks: {} in the table ({}x{}x{}), {} with voxels, {} constant, {} empty\n", s.bricksTotal,
                           grid.info.brick_dims.x, grid.info.brick_dims.y, grid.info.brick_dims.z, s.bricksWithVoxels,
                           s.bricksConstant, s.bricksEmpty);
  double perChannel = double(s.voxelBytes) / 4.0;
  std::cout << fmt::format("storage: {}; brick table {} ({} of {} nodes of 4^3 bricks stored; dense {})\n",
                           storageName(grid.storage), mib(double(s.headerBytes)), grid.table.storedNodes(),
                           grid.table.nodes.size(), mib(double(s.denseHeaderBytes)));
  std::cout << fmt::format("  sigma_t (from \"{}\"): {}\n", scene.volume.densityGrid, mib(perChannel));
  std::cout << fmt::format("  k_e rgb (from \"{}\"): {}\n",
                           scene.volume.emission.mode == EmissionMode::None ? "-" : scene.volume.emission.grid,
                           mib(3 * perChannel));
  double total = double(s.headerBytes + s.voxelBytes);
  std::cout << fmt::format("  total {}; dense float of the same 4 channels over the active bbox {} (ratio {:.2f}x); VDB file {}\n",
                           mib(total), mib(double(s.denseFloatBytes)), total > 0 ? double(s.denseFloatBytes) / total : 0.0,
                           mib(double(field.fileBytes)));
  {
    // The voxel pool as the renderer uploads it (render/voxel_pages.h).
    const uint32_t shift = voxelPageShift(ctx, grid.storage);
    const uint64_t pages = voxelPageCount(grid, shift);
    std::cout << fmt::format("  voxel pool: {} in {} device buffer{} of up to {} blocks ({}), read by device address\n",
                             mib(double(grid.voxels.bytes())), pages, pages == 1 ? "" : "s", uint64_t(1) << shift,
                             mib(double(uint64_t(1) << shift) * gpu::brick_block_words(grid.storage) * 4.0));
    // The headers and the emission alias table likewise, in pages of up to one allocation (no ceiling but memory).
    auto paged = [&](const char* what, uint64_t count, uint64_t entryBytes) {
      const uint32_t s = tablePageShift(ctx, entryBytes, ~uint64_t(0));  // the largest page this device allows
      const uint64_t pages = std::max<uint64_t>(1, (count + (uint64_t(1) << s) - 1) >> s);
      std::cout << fmt::format("  {}: {} ({}) in {} device buffer{} of up to {} entries, read by device address\n", what, count,
                               mib(double(count * entryBytes)), pages, pages == 1 ? "" : "s", uint64_t(1) << s);
    };
    paged("brick headers", grid.table.headers.size(), sizeof(gpu::BrickHeader));
    paged("emission alias slots", grid.emission.size(), sizeof(gpu::AliasSlot));
  }
  if (loaded.fromCache)
    std::cout << fmt::format("  loading: from the brick cache: VDB hashed in {:.2f} s, cache mapped and verified in {:.2f} s; "
                             "peak memory {:.0f} MiB\n",
                             loaded.hashSeconds, loaded.buildSeconds, peakLoadMiB);
  else
    std::cout << fmt::format("  loading: {}VDB read in {:.2f} s, bricks built in {:.2f} s ({} threads); peak memory {:.0f} MiB\n",
                             loaded.hashSeconds > 0 ? fmt::format("VDB hashed in {:.2f} s, ", loaded.hashSeconds) : "",
                             loaded.readSeconds, loaded.buildSeconds, tbb::this_task_arena::max_concurrency(), peakLoadMiB);
  std::cout << "  brick cache: " << loaded.cache
            << (loaded.cache.rfind("off", 0) == 0
                    ? std::string()
                    : fmt::format(" (keyed by the VDB's content, the brick-shaping settings and the brick builder {})", kBrickBuilderHash))
            << "\n";
  if (const VelocityCells* v = loaded.velocity.cells.get())
    std::cout << fmt::format("  velocity cells: {}x{}x{} ({} brick{} of margin), {:.2f} MiB, {} emitting, built in {:.2f} s from {}\n",
                             v->dims.x, v->dims.y, v->dims.z, v->marginBricks, v->marginBricks == 1 ? "" : "s",
                             double(v->bytes()) / (1 << 20),
                             v->emittingCells, loaded.velocity.seconds, loaded.velocity.grids);
  const char* names[4] = {"sigma_t", "k_e.r", "k_e.g", "k_e.b"};
  for (int c = 0; c < 4; ++c)
    std::cout << fmt::format("  max quantisation error {}: {:.4g} (max value {:.4g})\n", names[c], s.maxQuantisationError[c],
                             s.maxValue[c]);
  std::cout << "effects:\n";
  for (auto& e : sceneEffects(scene, s, environment.get(), loaded.velocity.cells.get(), loaded.velocity.grids))
    std::cout << "  " << formatEffect(e) << "\n";
  if (std::max(s.maxValue[1], std::max(s.maxValue[2], s.maxValue[3])) <= 0.0f) {
    const std::string why = explainNoEmission(scene.volume, field);
    if (!why.empty()) std::cout << "  warning: nothing emits: " << why << "\n";
  }
  // What `ember render` would hold for this film (default kernel), and whether it fits.
  RenderSettings rs = settingsFromScene(scene, environment);
  rs.velocity = loaded.velocity.cells;
  const WavePlan plan = planWaves(rs, deviceLimits(ctx), sceneUploadBytes(ctx, grid, environment.get(), rs.velocity.get(), rs.voxelPageBlocks));
  std::cout << fmt::format("render memory, {}x{} film: {}\n", scene.width, scene.height, describeMemory(plan));
  try {
    checkRenderFitsMemory(ctx, rs, grid, scene.path.string());
    std::cout << fmt::format("  fits the {:.2f} GiB of {}\n", double(ctx.heapBytes()) / double(1ull << 30), ctx.deviceName());
  } catch (const InputError& e) {
    std::cout << "  warning: " << e.what() << "\n";
  }
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto a = std::make_shared<InfoArgs>();
  CLI::App* c = app.add_subcommand("info", "Describe a scene: device, grids, bricks, memory, effects");
  c->add_option("scene", a->scene, "Scene file (JSON)")->required();
  c->add_option("--device", a->device, "Vulkan device index or name");
  c->add_option("--cache", a->cache, "Brick cache: auto (default: for VDBs of 64 MiB or more) | on | off | verify (on, with every check in full)");
  c->add_option("--cache-dir", a->cacheDir, "Brick cache folder (default: $EMBER_CACHE_DIR, else ~/.cache/ember/bricks)");
  c->add_option("--width", a->width, "Film width to state the render memory for (default: the scene's)");
  c->add_option("--height", a->height, "Film height to state the render memory for");
  c->callback([a] { run(*a); });
}

}  // namespace ember::cli
