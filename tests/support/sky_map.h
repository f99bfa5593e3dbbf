// A small lat-long environment map for tests: a sky gradient, a small hot sun
// (rows 3-4, columns 8-11) and one black row (row 12), rotated.
#pragma once
#include <memory>

#include "light/environment_light.h"

namespace ember::test {

constexpr uint32_t kSkyWidth = 32, kSkyHeight = 16, kSkyBlackRow = 12;

std::shared_ptr<const EnvironmentLight> skyMap(float sunRadiance = 400.0f);

}  // namespace ember::test
