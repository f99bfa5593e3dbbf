// The effects a scene calls for, each with the reason, for `ember info` and the
// first lines of `ember render`.
#pragma once
#include <string>
#include <vector>

#include "light/environment_light.h"
#include "scene/scene.h"
#include "volume/bricks/brick_grid.h"
#include "volume/motion/velocity_cells.h"

namespace ember {

struct Effect {
  std::string name;
  bool on = false;
  std::string reason;
};

// `environment` is the scene's loaded environment light (null: none);
// `velocity` its velocity cells (null: none) read from `velocityGrids`.
std::vector<Effect> sceneEffects(const Scene& scene, const BrickGridStats& stats, const EnvironmentLight* environment,
                                 const VelocityCells* velocity = nullptr, const std::string& velocityGrids = "");
std::string formatEffect(const Effect& e);

}  // namespace ember
