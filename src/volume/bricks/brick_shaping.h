// The scene's volume settings that shape its bricks (grids, scales, storage,
// emission mapping; not the filter or phase, which act at render time), as
// named in the scene file: part of every render identity (render/render_identity.h),
// and of the brick cache's key (volume/cache/brick_cache.h) with the VDB's content.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "scene/scene.h"

namespace ember {

std::vector<std::pair<std::string, std::string>> brickShapingFields(const VolumeSpec& volume);

}  // namespace ember
