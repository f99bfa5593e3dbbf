// What the unbiasedness tests iterate over and build from: every segment
// estimator with every weight of the combined one, and a deterministic hash for
// heterogeneous test fields.
#pragma once
#include <cstdint>

#include <glm/glm.hpp>

#include "shared/bindings.h"

namespace ember::test {

struct SegmentEstimator {
  uint32_t estimator, weight;  // EMBER_ESTIMATOR_*, EMBER_WEIGHT_* (combined only)
  const char* name;
};

// point, line, combined/majorant, combined/local, combined/residual (in this order).
inline constexpr SegmentEstimator kSegmentEstimators[] = {{EMBER_ESTIMATOR_POINT, 0, "point"},
                                                          {EMBER_ESTIMATOR_LINE, 0, "line"},
                                                          {EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_MAJORANT, "combined/majorant"},
                                                          {EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_LOCAL, "combined/local"},
                                                          {EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_RESIDUAL, "combined/residual"}};

// Uniform in [0, 1) from a voxel and a salt (24 bits).
inline double hash01(glm::ivec3 v, uint32_t salt) {
  uint32_t h = uint32_t(v.x) * 73856093u ^ uint32_t(v.y) * 19349663u ^ uint32_t(v.z) * 83492791u ^ salt * 2654435761u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return double(h & 0xFFFFFFu) / double(1u << 24);
}

}  // namespace ember::test
