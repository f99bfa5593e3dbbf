// Error versus time: renders a configuration progressively, measuring its
// error against a reference at log-spaced checkpoints (spp 1, 2, 4, ... and a
// last one that ends at the time budget), over independent seeds; then the
// CSV and the summary table (time to a target error, efficiency, ratios).
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/image_metrics.h"
#include "render/renderer.h"

namespace ember {

// One point of the study: a technique and the quality knobs.
struct ConvergenceConfig {
  std::string label;  // e.g. "fnee/combined" (+ "/u8" etc. for knobs that vary)
  uint32_t technique = EMBER_TECHNIQUE_PT;
  uint32_t estimator = EMBER_ESTIMATOR_COMBINED;
  uint32_t combinedWeight = EMBER_WEIGHT_RESIDUAL;
  uint32_t storage = EMBER_STORAGE_FLOAT;
  uint32_t filter = EMBER_FILTER_TRILINEAR;
  uint32_t maxDepth = 16;
};

struct ConvergenceOptions {
  double budgetSeconds = 10.0;  // render time per configuration and repeat
  uint32_t repeats = 3;         // independent seeds
  uint32_t maxSpp = 1u << 30;   // stop earlier at this spp
  uint32_t baseSeed = 1;        // repeat r uses baseSeed + r
};

struct Checkpoint {
  std::string label;
  uint32_t repeat = 0, seed = 0, spp = 0;
  double seconds = 0;           // render time so far (GPU submits only)
  ImageMetrics metrics;         // against the reference: meanA is this image, meanB the reference
};

// Renders one repeat of `settings`, returning its checkpoints; `finalImage`
// (optional) receives the image at the end of the budget.
std::vector<Checkpoint> measureConvergence(const vkx::Context& ctx, const BrickGrid& grid, RenderSettings settings,
                                           const std::string& label, const Image& reference,
                                           const ConvergenceOptions& options, uint32_t repeat, Image* finalImage);

void writeConvergenceCsv(const std::filesystem::path& path, const std::vector<ConvergenceConfig>& configs,
                         const std::vector<Checkpoint>& checkpoints);

// Per configuration at the end of its budget (mean over repeats): spp,
// seconds, RMSE, relMSE (+- standard deviation over repeats), time to reach
// `targetRelMse`, efficiency 1 / (MSE * seconds) and its ratio to `baseline`.
std::string convergenceSummary(const std::vector<ConvergenceConfig>& configs, const std::vector<Checkpoint>& checkpoints,
                               const std::string& baseline, double targetRelMse);

// Least-squares slope of log(y) against log(x) (points with x, y > 0).
double logLogSlope(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace ember
