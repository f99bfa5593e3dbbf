// The emission sampling distribution p_V over bricks as an alias table whose
// realised probabilities are known exactly (estimators.md, "Next-event
// techniques"). The sampler (shared/sampling.h alias_slot, alias_choose) uses two
// 32-bit uniforms, so every brick's probability is a ratio of integers; the
// estimators divide by that realised probability, not by the nominal weight
// share. A float CDF searched with a 24-bit uniform realised probabilities in
// steps of 2^-24 instead: bricks below a step could never be drawn while their
// nominal p_V was still divided by (issue 11: 2,841 of 100k log-normal bricks).
#pragma once
#include <cstdint>
#include <vector>

#include "shared/gpu_types.h"

namespace ember {

struct EmissionEntry {
  uint32_t brick;   // brick table index
  double weight;    // > 0: any positive weight is unbiased (it is a sampling density)
};

struct EmissionDistribution {
  std::vector<gpu::EmissionAliasSlot> slots;  // one per entry
  std::vector<double> probability;            // realised probability of entries[i], > 0, sums to 1
};

// Vose's alias method in double; thresholds rounded to 32 bits (at least 1, so
// every entry keeps a positive realised probability), then the realised
// probabilities computed exactly from the integer table.
EmissionDistribution buildEmissionDistribution(const std::vector<EmissionEntry>& entries);

// Realised probability of every entry of `slots` (indexed like the entries that
// built them, through `brick` -> position in `bricks`).
std::vector<double> aliasRealisedProbabilities(const std::vector<gpu::EmissionAliasSlot>& slots,
                                               const std::vector<uint32_t>& bricks);

}  // namespace ember
