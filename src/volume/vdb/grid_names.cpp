#include "volume/vdb/grid_names.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>


namespace ember {
namespace {

// "density[1]" -> "density"
std::string baseName(const std::string& name) {
  const size_t open = name.rfind('[');
  if (open == std::string::npos || open == 0 || name.back() != ']') return name;
  for (size_t i = open + 1; i + 1 < name.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) return name;
  return name.substr(0, open);
}

bool isScalar(const GridNameType& g) { return g.type == "float" || g.type == "double"; }

// The first grid called one of `names` (the preferred name first; duplicates' [k]
// ignored), whatever its type: the loader then names a wrong type precisely.
const GridNameType* firstOf(const std::vector<GridNameType>& grids, const std::vector<std::string>& names) {
  for (const auto& n : names)
    for (const auto& g : grids)
      if (baseName(g.name) == n) return &g;
  return nullptr;
}

std::string listGrids(const std::vector<GridNameType>& grids) {
  std::string list;
  for (const auto& g : grids) list += fmt::format("{}\"{}\" ({})", list.empty() ? "" : ", ", g.name, g.type);
  return list.empty() ? "no grids" : list;
}

}  // namespace

GridRole gridRoleOf(const std::string& name) {
  std::string n = baseName(name);
  // Split vector components: vel.x, vel_x, velocity.y, v_z, ...
  if (n.size() > 2 && (n[n.size() - 2] == '.' || n[n.size() - 2] == '_') &&
      (n.back() == 'x' || n.back() == 'y' || n.back() == 'z')) {
    const std::string stem = n.substr(0, n.size() - 2);
    if (stem == "vel" || stem == "velocity" || stem == "v") return GridRole::Velocity;
  }
  if (n == "density") return GridRole::Density;
  if (n == "temperature" || n == "heat") return GridRole::Temperature;
  if (n == "flame" || n == "flames") return GridRole::Flame;
  if (n == "vel" || n == "velocity" || n == "v") return GridRole::Velocity;
  return GridRole::Other;
}

const char* gridRoleName(GridRole role) {
  switch (role) {
    case GridRole::Density: return "density";
    case GridRole::Temperature: return "temperature";
    case GridRole::Flame: return "flame";
    case GridRole::Velocity: return "velocity";
    default: return "other";
  }
}

std::vector<std::string> chooseGrids(VolumeSpec& spec, const std::vector<GridNameType>& grids, const std::string& file) {
  std::vector<std::string> notes;
  if (spec.densityGrid.empty()) {
    if (const GridNameType* g = firstOf(grids, {"density"})) {
      spec.densityGrid = baseName(g->name);
      notes.push_back(fmt::format("density grid \"{}\" (volume.density_grid names none: the name tools write)", spec.densityGrid));
    } else {
      // No grid is called density: a file of one scalar grid (whatever its name) is that grid.
      std::vector<const GridNameType*> candidates;
      for (const auto& g : grids)
        if (isScalar(g) && gridRoleOf(g.name) == GridRole::Other) candidates.push_back(&g);
      if (candidates.size() != 1)
        throw InputError(fmt::format("{}: no grid named \"density\" and volume.density_grid names none (found: {}); "
                                     "set volume.density_grid to the grid that holds density",
                                     file, listGrids(grids)));
      spec.densityGrid = candidates.front()->name;
      notes.push_back(fmt::format("density grid \"{}\" (volume.density_grid names none, no grid is called \"density\", "
                                  "and it is the file's only other scalar grid)",
                                  spec.densityGrid));
    }
  }
  EmissionSpec& em = spec.emission;
  if (em.mode == EmissionMode::Auto) {
    // Temperature first: a blackbody needs no colour, and pyro solvers write it with flame.
    if (const GridNameType* g = firstOf(grids, {"temperature", "heat"})) {
      em.mode = EmissionMode::Blackbody;
      em.grid = baseName(g->name);
      notes.push_back(fmt::format("emission: blackbody of temperature grid \"{}\" (volume.emission names no grid: "
                                  "temperature and heat are what tools write)",
                                  em.grid));
    } else if (const GridNameType* f = firstOf(grids, {"flame", "flames"})) {
      em.mode = EmissionMode::Grid;
      em.grid = baseName(f->name);
      notes.push_back(fmt::format("emission: grid \"{}\" x scale x color (volume.emission names no grid and the file has "
                                  "no temperature grid)",
                                  em.grid));
    } else {
      throw InputError(fmt::format("{}: volume.emission names no grid and the file has none of \"temperature\", \"heat\", "
                                   "\"flame\", \"flames\" (found: {}); set volume.emission.grid or temperature_grid",
                                   file, listGrids(grids)));
    }
  }
  return notes;
}

}  // namespace ember
