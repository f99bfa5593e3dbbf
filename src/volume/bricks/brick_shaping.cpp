#include "volume/bricks/brick_shaping.h"

#include <fmt/format.h>

#include "scene/value_text.h"

namespace ember {

using value_text::value;

namespace {

const char* emissionModeName(EmissionMode m) {
  return m == EmissionMode::None ? "none" : m == EmissionMode::Grid ? "grid" : m == EmissionMode::Blackbody ? "blackbody" : "auto";
}

}  // namespace

std::vector<std::pair<std::string, std::string>> brickShapingFields(const VolumeSpec& v) {
  std::vector<std::pair<std::string, std::string>> f;
  auto add = [&](const std::string& name, const std::string& val) { f.emplace_back(name, val); };
  add("volume.density_grid", v.densityGrid);
  add("volume.sigma_t_scale", value(v.sigmaTScale));
  add("volume.storage", storageName(v.storage));
  add("volume.transform", value(v.worldFromVdbWorld));
  add("volume.level_set", v.levelSet == LevelSetMode::Fog ? "fog" : "refuse");
  // Named only when not the default, so films and caches of openvdb scenes keep their identity.
  if (v.convention != VolumeConvention::OpenVdb) {
    add("volume.convention", conventionName(v.convention));
    add("volume.voxel_placement", fmt::format("{}", v.voxelPlacement));
  }
  const EmissionSpec& e = v.emission;
  add("volume.emission.mode", emissionModeName(e.mode));
  if (e.mode != EmissionMode::None) {
    add("volume.emission.grid", e.grid);
    add("volume.emission.scale", value(e.scale));
    add("volume.emission.weighting", e.weighting == EmissionWeighting::None ? "none" : "absorption");
    // k_e = sigma_a Le: the bricks hold the albedo's share.
    if (e.weighting == EmissionWeighting::Absorption) add("volume.albedo", value(v.albedo));
    if (e.mode == EmissionMode::Grid) add("volume.emission.color", value(e.color));
    if (e.mode == EmissionMode::Blackbody) {
      add("volume.emission.temperature_scale", value(e.temperatureScale));
      add("volume.emission.temperature_offset", value(e.temperatureOffset));
      add("volume.emission.temperature_mapping",
          e.temperatureMapping == TemperatureMapping::ScaleThenOffset ? "scale_then_offset" : "offset_then_scale");
      add("volume.emission.temperature_cutoff", value(e.temperatureCutoff));
      add("volume.emission.reference_kelvin", value(e.referenceKelvin));
      if (e.law == BlackbodyLaw::Cycles) {
        add("volume.emission.law", "cycles");
        add("volume.emission.blackbody_intensity", value(e.blackbodyIntensity));
        add("volume.emission.blackbody_tint", value(e.tint));
      }
      if (e.law == BlackbodyLaw::Pbrt) add("volume.emission.law", "pbrt");
      if (lawAfterInterpolation(e.law))
        add("volume.temperature_refine", v.temperatureRefine == 0 ? "auto" : fmt::format("{}", v.temperatureRefine));
    }
  }
  return f;
}

}  // namespace ember
