// Which grids of a VDB file a scene uses when it names none: the names that
// simulation tools write (Houdini's pyro, Blender's fluid cache, EmberGen), one
// table for the loader, `render` and `info`.
#pragma once
#include <string>
#include <vector>

#include "scene/scene.h"

namespace ember {

// What a grid's name says it holds.
enum class GridRole { Other, Density, Temperature, Flame, Velocity };

// By the names tools write: density; temperature, heat; flame, flames; vel,
// velocity, v (and their split components vel.x, vel_x, ...). A duplicate's
// "[k]" suffix is ignored.
GridRole gridRoleOf(const std::string& name);
const char* gridRoleName(GridRole role);

struct GridNameType {
  std::string name;  // as a scene names it (duplicates: "density[1]")
  std::string type;  // OpenVDB value type: "float", "double", "vec3s", ...
};

// Fills in what `spec` leaves to the file: an empty densityGrid, and emission
// mode Auto (a volume.emission that names no grid). Returns one line per choice,
// saying which grid and why; throws InputError naming the scene key and the
// grids found when no grid fits. `file` names the file in messages.
std::vector<std::string> chooseGrids(VolumeSpec& spec, const std::vector<GridNameType>& grids, const std::string& file);

}  // namespace ember
