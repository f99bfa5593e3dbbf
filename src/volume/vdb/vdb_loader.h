// OpenVDB file -> VolumeField: reads the density grid and the emission (or
// temperature) grid of a scene, maps them to sigma_t and k_e, and validates
// them (missing grids, non-finite voxels, negative densities).
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "volume/motion/velocity_cells.h"
#include "volume/bricks/volume_field.h"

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

// Fills in the grids `spec` leaves to the file (volume/vdb/grid_names.h) from the
// names and types in its header; returns what was chosen and why, one line each.
std::vector<std::string> resolveGridNames(VolumeSpec& spec);

// How a loaded field's slabs will be read. Repeatable: any slab, any number of
// times (tests, converge's several builds). OnceAscending: each slab at most
// once, in ascending z (one brick build): each layer of the grids' leaves is
// dropped once its slab is made, so loading holds the grids' topology and about
// one layer of voxels whatever the VDB's size; asking a slab again throws.
enum class FieldReads { Repeatable, OnceAscending };

// `warn` receives warnings (one line each, e.g. clamped negative densities).
// Grids the scene leaves unnamed are resolved on a copy of `spec`; callers that
// state the choice or key renders by it call resolveGridNames first.
VolumeField loadVolumeField(const VolumeSpec& spec, const std::function<void(const std::string&)>& warn,
                            FieldReads reads = FieldReads::Repeatable);

// A VDB's velocity grid for volume.motion: a vec3 grid (Houdini's "vel",
// Blender's "velocity", "v") or split float components (vel.x / vel_x, ...),
// named by volume.motion.velocity_grid or found by those names. Its vectors are
// world velocities (per second, or per frame with unit "frame"), sampled
// trilinearly in its own index space (0 outside its active voxels) wherever the
// brick lattice asks, and mapped into the density grid's index units per frame.
struct VelocitySource {
  std::string grids;        // what was read: "\"vel\" (vec3s)", or the three components
  std::string why;          // how it was found (by name, or named by the scene)
  VelocitySampler sampler;  // at local index positions (local (0,0,0) = VDB index originVoxel)
  double voxelSize = 0;     // the density grid's voxel length along x (VDB world units)
  double unitsPerFrame = 1; // the grid's time unit per frame: 1 / fps (unit second) or 1 (unit frame)
  // volume.motion.max_speed (world units per unit, after the scale) in local index units per frame.
  double indexSpeed(double worldSpeed) const { return worldSpeed / voxelSize * unitsPerFrame; }
};

// nullopt: volume.motion.velocity_grid is "none", or the scene names none and
// the file has none. `spec`'s grid names resolved (the density grid's transform is read).
// latticeRefine: the bricks' lattice is the density grid's refined that many times per axis.
std::optional<VelocitySource> loadVelocitySource(const VolumeSpec& spec, glm::ivec3 originVoxel, int latticeRefine,
                                                 const std::function<void(const std::string&)>& warn);

}  // namespace ember
