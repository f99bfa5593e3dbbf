// ember info SCENE.json: device, grids, brick statistics, memory, effects.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "scene/effects.h"
#include "scene/scene.h"
#include "volume/brick_grid.h"
#include "volume/vdb_loader.h"
#include "vk/context.h"

namespace ember::cli {
namespace {

std::string mib(double bytes) { return fmt::format("{:.2f} MiB", bytes / (1 << 20)); }

void run(const std::string& scenePath, const std::string& device) {
  Scene scene = loadScene(scenePath);
  auto warn = [](const std::string& m) { std::cout << "warning: " << m << "\n"; };
  VolumeField field = loadVolumeField(scene.volume, warn);
  auto environment = loadEnvironment(scene.path, scene.environment, warn);
  BrickGrid grid = buildBrickGrid(field, scene.volume.storage);
  const BrickGridStats& s = grid.stats;

  vkx::ContextOptions co;
  co.device = device;
  co.allowOldDriver = true;
  vkx::Context ctx(co);
  std::cout << fmt::format("device: {} ({})\n", ctx.deviceName(), ctx.driverInfo());
  std::cout << fmt::format("volume: {} ({})\n", scene.volume.file.string(), mib(double(field.fileBytes)));
  for (auto& g : listVdbGrids(scene.volume.file))
    std::cout << fmt::format("  grid \"{}\" ({}): {} active voxels, {} leaves, bbox [{} {} {}]..[{} {} {}]\n", g.name, g.type,
                             g.activeVoxels, g.leafNodes, g.voxelMin.x, g.voxelMin.y, g.voxelMin.z, g.voxelMax.x,
                             g.voxelMax.y, g.voxelMax.z);
  std::cout << fmt::format("bricks: {} in the table ({}x{}x{}), {} with voxels, {} constant, {} empty\n", s.bricksTotal,
                           grid.info.brick_dims.x, grid.info.brick_dims.y, grid.info.brick_dims.z, s.bricksWithVoxels,
                           s.bricksConstant, s.bricksEmpty);
  double perChannel = double(s.voxelBytes) / 4.0;
  std::cout << fmt::format("storage: {}; brick headers {}\n", storageName(grid.storage), mib(double(s.headerBytes)));
  std::cout << fmt::format("  sigma_t (from \"{}\"): {}\n", scene.volume.densityGrid, mib(perChannel));
  std::cout << fmt::format("  k_e rgb (from \"{}\"): {}\n",
                           scene.volume.emission.mode == EmissionMode::None ? "-" : scene.volume.emission.grid,
                           mib(3 * perChannel));
  double total = double(s.headerBytes + s.voxelBytes);
  std::cout << fmt::format("  total {}; dense float of the same 4 channels over the active bbox {} (ratio {:.2f}x); VDB file {}\n",
                           mib(total), mib(double(s.denseFloatBytes)), total > 0 ? double(s.denseFloatBytes) / total : 0.0,
                           mib(double(field.fileBytes)));
  const char* names[4] = {"sigma_t", "k_e.r", "k_e.g", "k_e.b"};
  for (int c = 0; c < 4; ++c)
    std::cout << fmt::format("  max quantisation error {}: {:.4g} (max value {:.4g})\n", names[c], s.maxQuantisationError[c],
                             s.maxValue[c]);
  std::cout << "effects:\n";
  for (auto& e : sceneEffects(scene, s, environment.get())) std::cout << "  " << formatEffect(e) << "\n";
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto scene = std::make_shared<std::string>();
  auto device = std::make_shared<std::string>();
  CLI::App* c = app.add_subcommand("info", "Describe a scene: device, grids, bricks, memory, effects");
  c->add_option("scene", *scene, "Scene file (JSON)")->required();
  c->add_option("--device", *device, "Vulkan device index or name");
  c->callback([scene, device] { run(*scene, *device); });
}

}  // namespace ember::cli
