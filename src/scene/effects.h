// The effects a scene calls for, each with the reason, for `ember info` and the
// first lines of `ember render`.
#pragma once
#include <string>
#include <vector>

#include "scene/scene.h"
#include "volume/brick_grid.h"

namespace ember {

struct Effect {
  std::string name;
  bool on = false;
  std::string reason;
};

std::vector<Effect> sceneEffects(const Scene& scene, const BrickGridStats& stats);
std::string formatEffect(const Effect& e);

}  // namespace ember
