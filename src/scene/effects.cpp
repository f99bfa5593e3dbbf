#include "scene/effects.h"

#include <fmt/format.h>

namespace ember {

std::vector<Effect> sceneEffects(const Scene& scene, const BrickGridStats& stats, const EnvironmentLight* environment,
                                 const VelocityCells* velocity, const std::string& velocityGrids) {
  const VolumeSpec& v = scene.volume;
  std::vector<Effect> e;
  float maxKe = std::max(stats.maxValue[1], std::max(stats.maxValue[2], stats.maxValue[3]));
  if (v.emission.mode == EmissionMode::None) e.push_back({"emission", false, "no emission in the scene"});
  else if (maxKe <= 0.0f) e.push_back({"emission", false, fmt::format("grid \"{}\" emits nothing", v.emission.grid)});
  else
    e.push_back({"emission", true,
                 fmt::format("{} grid \"{}\", max k_e {:.4g}",
                             v.emission.mode == EmissionMode::Grid ? "emission" : "blackbody of temperature",
                             v.emission.grid, maxKe)});
  const uint64_t vacuum = stats.bricksVacuumEmission[v.filter];
  if (maxKe > 0.0f && vacuum > 0)
    e.push_back({"emission where sigma_t = 0", true,
                 fmt::format("{} bricks: no collision can happen there, so the point and majorant-combined estimators "
                             "collect it by the line integral",
                             vacuum)});
  float maxAlbedo = std::max(v.albedo.x, std::max(v.albedo.y, v.albedo.z));
  const uint32_t technique = scene.integrator.technique;
  const bool scatters = v.scatters();
  if (!scatters) e.push_back({"scattering", false, "albedo is 0"});
  else
    e.push_back({"scattering", true,
                 fmt::format("albedo up to {:.3g}, Henyey-Greenstein g = {:.3g}, max depth {}, roulette from depth {}, technique {}{}",
                             maxAlbedo, v.phaseG,
                             depthName(scene.integrator.maxDepth), scene.integrator.rrDepth,
                             techniqueName(technique),
                             (technique == EMBER_TECHNIQUE_NEE || technique == EMBER_TECHNIQUE_NEE_RR) &&
                                     stats.voxelsEmittingInMedium > 0 && maxKe > 0.0f
                                 ? " (warning: the medium scatters inside its emitters, where point-sampled nee has "
                                   "infinite variance (1/r^2 of the sampled point): images read low with a small-looking "
                                   "error; use fnee)"
                                 : "")});
  if (scatters && (v.albedo.x != v.albedo.y || v.albedo.y != v.albedo.z))
    e.push_back({"chromatic albedo", true, fmt::format("({:.3g}, {:.3g}, {:.3g})", v.albedo.x, v.albedo.y, v.albedo.z)});
  else
    e.push_back({"chromatic albedo", false, scatters ? "grey albedo" : "no scattering"});
  if (scatters)
    e.push_back({"exact integration", false, "the volume scatters: paths are random walks"});
  else if (scene.integrator.exact)
    e.push_back({"exact integration", true, "no scattering: each camera ray is integrated exactly (--exact off for random walks)"});
  else
    e.push_back({"exact integration", false, fmt::format("turned off: stochastic {} estimator", estimatorName(scene.integrator.estimator))});
  if (environment)
    e.push_back({"environment", true, environment->description});
  else
    e.push_back({"environment", false, "the scene has no environment light"});
  {
    const auto& keys = v.transformKeys;
    const glm::vec2 sh = scene.camera.shutter;
    if (transformMoves(keys, sh.x, sh.y))
      e.push_back({"motion", true, fmt::format("volume.transform has {} keys moving it over the shutter [{}, {}] frames "
                                               "(transform blur)", keys.size(), sh.x, sh.y)});
    else if (keys.size() >= 2)
      e.push_back({"motion", false, sh.x < sh.y ? fmt::format("volume.transform's keys do not move it over the shutter [{}, {}]", sh.x, sh.y)
                                                : "camera.shutter is closed (open == close): no motion blur"});
    else
      e.push_back({"motion", false, "the scene has no motion (no transform keys)"});
  }
  {
    const glm::vec2 sh = scene.camera.shutter;
    if (velocity && velocity->moves())
      e.push_back({"velocity blur", true,
                   fmt::format("{}: cells up to {:.3g} voxels per frame{}, shutter [{}, {}] frames: motion radius {:.3g} "
                               "voxels, {} brick{} of margin, seams between cells up to {:.2g} voxels; {} cell{} clamped",
                               velocityGrids, velocity->maxSpeed,
                               velocity->rawMaxSpeed > velocity->maxSpeed * 1.000001
                                   ? fmt::format(" (clamped from {:.3g} by volume.motion.max_speed)", velocity->rawMaxSpeed)
                                   : "",
                               sh.x, sh.y, velocity->radius, velocity->marginBricks, velocity->marginBricks == 1 ? "" : "s",
                               velocity->maxSeam, velocity->clampedCells, velocity->clampedCells == 1 ? "" : "s")});
    else if (velocity)
      e.push_back({"velocity blur", false, fmt::format("{} is zero in every cell", velocityGrids)});
    else if (sh == glm::vec2(0.0f))
      e.push_back({"velocity blur", false, "camera.shutter is at frame time 0 (the VDB's): nothing to advect"});
    else if (v.motion.grid == "none")
      e.push_back({"velocity blur", false, "volume.motion.velocity_grid is \"none\""});
    else
      e.push_back({"velocity blur", false, "the VDB has no velocity grid (vel, velocity, v; or volume.motion.velocity_grid)"});
  }
  e.push_back({"filter", v.filter == EMBER_FILTER_TRILINEAR, filterName(v.filter)});
  e.push_back({"quantised storage", v.storage != EMBER_STORAGE_FLOAT, storageName(v.storage)});
  return e;
}

std::string formatEffect(const Effect& e) {
  if (e.name == "filter" || e.name == "quantised storage") return fmt::format("{}: {}", e.name, e.reason);
  return fmt::format("{}: {} - {}", e.name, e.on ? "on" : "off", e.reason);
}

}  // namespace ember
