// Runs a test shader (shaders/tests/*.comp) once over a set of path slots with
// every binding filled: the frame constants, an optional brick grid with its
// emission CDF, and an optional environment light. The probe reads its inputs
// from the paths and writes its outputs back into them.
#pragma once
#include <vector>

#include "light/environment_light.h"
#include "shared/gpu_types.h"
#include "volume/bricks/brick_grid.h"
#include "vk/compute_passes.h"

namespace ember::test {

// `spec`: the pipeline's specialisation constants (filter, storage, ...; defaults otherwise).
void runProbe(const char* shader, gpu::FrameConstants frame, const BrickGrid* grid, const EnvironmentLight* environment,
              std::vector<gpu::PathState>& paths, const vkx::SpecConstants& spec = {});

}  // namespace ember::test
