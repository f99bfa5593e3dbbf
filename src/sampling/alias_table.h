// Alias tables whose realised probabilities are known exactly: the emission
// distribution p_V over bricks and the environment map's texel distribution
// (estimators.md, "Next-event techniques"). The sampler (shared/sampling.h
// alias_slot, alias_choose) uses two 32-bit uniforms, so every entry's
// probability is a ratio of integers; the estimators divide by that realised
// probability, not by the nominal weight share. A float CDF searched with a
// 24-bit uniform realised probabilities in steps of 2^-24 instead: entries
// below a step could never be drawn while their nominal pdf was still divided
// by (issue 11: 616,964 of 1M log-normal bricks).
#pragma once
#include <cstdint>
#include <vector>

#include "shared/gpu_types.h"

namespace ember {

struct AliasEntry {
  uint32_t index;   // what a draw returns (brick table index, texel index)
  double weight;    // > 0: any positive weight is unbiased (it is a sampling density)
};

struct AliasTable {
  std::vector<gpu::AliasSlot> slots;  // one per entry
  std::vector<double> probability;    // realised probability of entries[i], > 0, sums to 1
};

// Vose's alias method in double; thresholds rounded to 32 bits (at least 1, so
// every entry keeps a positive realised probability), then the realised
// probabilities computed exactly from the integer table.
AliasTable buildAliasTable(const std::vector<AliasEntry>& entries);

// Realised probability of each of `indices` under `slots` (the sampler's
// arithmetic, enumerated exactly).
std::vector<double> aliasRealisedProbabilities(const std::vector<gpu::AliasSlot>& slots,
                                               const std::vector<uint32_t>& indices);

}  // namespace ember
