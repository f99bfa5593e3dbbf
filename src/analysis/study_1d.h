// The seed's 1D study (supplemental Fig. 1): three 1D volumes of 100 voxels,
// swept in density scale so the total transmittance spans 0.99..1e-6, with the
// emission normalised so the exact radiance along the axis is 1; rendered by
// ember's own GPU estimators (nearest filtering: sigma_t and k_e constant per
// voxel, so the exact value is closed form) with 32 samples per estimate, and
// the RMSE over many independent estimates (one per pixel of an orthographic
// film whose rays all run along the volume's axis).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "vk/context.h"

namespace ember {

struct Study1dProfile {
  std::string name, description;
  std::vector<float> sigmaT, emission;  // per voxel, before density and emission scaling
};

// The three volumes (documented in docs/results.md and in study_1d.cpp).
std::vector<Study1dProfile> study1dProfiles();

// The estimators the study compares: point, line, and combined with each weight.
struct Study1dEstimator {
  uint32_t estimator, combinedWeight;
  const char* name;
};
std::vector<Study1dEstimator> study1dEstimators();

struct Study1dPoint {
  std::string profile;
  uint32_t estimator = 0, combinedWeight = 0;
  double transmittance = 0;   // exp(-optical depth of the whole volume)
  double densityScale = 0, emissionScale = 0;
  double exact = 0;           // exact radiance of the stored (float) volume, 1 up to rounding
  double mean = 0, stdError = 0, rmse = 0;  // over the estimates
  uint32_t estimates = 0, samples = 0;      // estimates of `samples` samples each
};

// Renders `side`^2 estimates of `samples` samples each.
Study1dPoint runStudy1d(const vkx::Context& ctx, const Study1dProfile& profile, double transmittance, uint32_t estimator,
                        uint32_t combinedWeight, uint32_t samples, uint32_t side, uint32_t seed);

// Exact radiance at the entry, looking through the whole volume, of piecewise
// constant sigma_t and k_e on voxels of `voxelLength`: sum_i k_i/s_i (1 - e^{-s_i h}) T_i.
double exactRadiance1d(const std::vector<float>& sigmaT, const std::vector<float>& emission, double voxelLength);

}  // namespace ember
