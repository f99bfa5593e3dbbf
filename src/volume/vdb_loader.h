// OpenVDB file -> VolumeField: reads the density grid and the emission (or
// temperature) grid of a scene, maps them to sigma_t and k_e, and validates
// them (missing grids, non-finite voxels, negative densities).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "volume/volume_field.h"

namespace ember {

struct GridSummary {
  std::string name;       // as a scene names it (duplicates: "density[1]")
  std::string type, gridClass;  // value type; "fog volume", "level set", ...
  bool empty = true;      // no active voxels (the bounds below are then meaningless)
  double voxelSize = 0;   // world length of a voxel along x
  glm::ivec3 voxelMin{0}, voxelMax{-1};
  uint64_t activeVoxels = 0, leafNodes = 0;
};

// Grids of a VDB file (name, value type, active bounding box).
std::vector<GridSummary> listVdbGrids(const std::filesystem::path& file);

// Kelvin of a temperature grid value under the scene's mapping (before the cutoff).
float temperatureKelvin(const EmissionSpec& em, float grid);

// Why a blackbody volume emits nothing ("" when it is not that): the grid's
// largest value and the Kelvin it maps to, and the likely fix (a relative
// grid, as Blender's, needs "convention": "blender" or a temperature_scale).
std::string explainNoEmission(const VolumeSpec& spec, const VolumeField& field);

// Fills in the grids `spec` leaves to the file (volume/grid_names.h) from the
// names and types in its header; returns what was chosen and why, one line each.
std::vector<std::string> resolveGridNames(VolumeSpec& spec);

// `warn` receives warnings (one line each, e.g. clamped negative densities).
// Grids the scene leaves unnamed are resolved on a copy of `spec`; callers that
// state the choice or key renders by it call resolveGridNames first.
VolumeField loadVolumeField(const VolumeSpec& spec, const std::function<void(const std::string&)>& warn);

}  // namespace ember
