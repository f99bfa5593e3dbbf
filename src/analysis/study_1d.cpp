#include "analysis/study_1d.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "render/renderer.h"
#include "volume/bricks/brick_grid.h"

namespace ember {

namespace {
constexpr int kVoxels = 100;
constexpr double kVoxelLength = 1.0 / kVoxels;  // the volume is one world unit long
}  // namespace

std::vector<Study1dProfile> study1dProfiles() {
  std::vector<Study1dProfile> p(3);
  p[0].name = "homogeneous";
  p[0].description = "sigma_t = 1, k_e = 1";
  p[1].name = "smooth";
  p[1].description = "sigma_t = 0.2 + 1.6 s^2 (denser with depth s), k_e = Gaussian bump at s = 0.5, width 0.15";
  p[2].name = "back-lit";
  p[2].description = "sigma_t = 1 + 0.8 sin(6 pi s) (oscillating), k_e = 1 in the last fifth, 0.02 elsewhere";
  for (int i = 0; i < kVoxels; ++i) {
    double s = (i + 0.5) / kVoxels;  // depth along the ray, 0 at the entry
    p[0].sigmaT.push_back(1.0f);
    p[0].emission.push_back(1.0f);
    p[1].sigmaT.push_back(float(0.2 + 1.6 * s * s));
    p[1].emission.push_back(float(std::exp(-std::pow((s - 0.5) / 0.15, 2.0))));
    p[2].sigmaT.push_back(float(1.0 + 0.8 * std::sin(6.0 * M_PI * s)));
    p[2].emission.push_back(s > 0.8 ? 1.0f : 0.02f);
  }
  return p;
}

std::vector<Study1dEstimator> study1dEstimators() {
  return {{EMBER_ESTIMATOR_POINT, 0, "point"},
          {EMBER_ESTIMATOR_LINE, 0, "line"},
          {EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_MAJORANT, "combined-majorant"},
          {EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_LOCAL, "combined-local"},
          {EMBER_ESTIMATOR_COMBINED, EMBER_WEIGHT_RESIDUAL, "combined-residual"}};
}

double exactRadiance1d(const std::vector<float>& sigmaT, const std::vector<float>& emission, double h) {
  double L = 0, T = 1;
  for (size_t i = 0; i < sigmaT.size(); ++i) {
    double s = sigmaT[i], k = emission[i];
    double tau = s * h;
    // k/s (1 - e^{-tau}), written with expm1 so a thin voxel keeps its digits (-> k h as s -> 0).
    L += T * (tau > 0 ? -std::expm1(-tau) / s : h) * k;
    T *= std::exp(-tau);
  }
  return L;
}

Study1dPoint runStudy1d(const vkx::Context& ctx, const Study1dProfile& profile, double transmittance, uint32_t estimator,
                        uint32_t combinedWeight, uint32_t samples, uint32_t side, uint32_t seed) {
  Study1dPoint r;
  r.profile = profile.name;
  r.estimator = estimator;
  r.combinedWeight = combinedWeight;
  r.transmittance = transmittance;
  double tau = 0;
  for (float s : profile.sigmaT) tau += s * kVoxelLength;
  r.densityScale = -std::log(transmittance) / tau;
  std::vector<float> sigma(profile.sigmaT.size()), emission(profile.emission.size());
  for (size_t i = 0; i < sigma.size(); ++i) sigma[i] = float(profile.sigmaT[i] * r.densityScale);
  r.emissionScale = 1.0 / exactRadiance1d(sigma, profile.emission, kVoxelLength);
  for (size_t i = 0; i < emission.size(); ++i) emission[i] = float(profile.emission[i] * r.emissionScale);
  r.exact = exactRadiance1d(sigma, emission, kVoxelLength);  // of the values the GPU reads

  // Voxel i covers world x in [(i - 0.5) h, (i + 0.5) h]; y and z span one voxel around 0.
  BrickGrid grid = buildBrickGrid(
      makeVolumeField(glm::ivec3(kVoxels, 1, 1),
                      [&](glm::ivec3 v) { return glm::vec4(sigma[size_t(v.x)], glm::vec3(emission[size_t(v.x)])); },
                      glm::scale(glm::mat4(1.0f), glm::vec3(float(kVoxelLength)))),
      EMBER_STORAGE_FLOAT);
  RenderSettings s;
  s.width = s.height = side;
  s.camera.position = {-1.0f, 0.0f, 0.0f};
  s.camera.lookAt = {1.0f, 0.0f, 0.0f};
  s.camera.projection = EMBER_PROJECTION_ORTHOGRAPHIC;
  s.camera.orthoHeight = float(0.2 * kVoxelLength);  // every ray stays well inside the one voxel row
  s.filter = EMBER_FILTER_NEAREST;
  s.estimator = estimator;
  s.combinedWeight = combinedWeight;
  s.seed = seed;
  Renderer renderer(ctx, grid, s);
  renderer.renderSamples(0, samples);
  const std::vector<gpu::FilmPixel> filmSums = renderer.film();
  const gpu::FilmPixel* f = filmSums.data();
  const uint32_t n = side * side;
  double sum = 0, sq = 0, err = 0;
  for (uint32_t i = 0; i < n; ++i) {
    double x = f[i].sum[0] / f[i].samples;
    sum += x;
    sq += x * x;
    err += (x - r.exact) * (x - r.exact);
  }
  r.estimates = n;
  r.samples = samples;
  r.mean = sum / n;
  r.stdError = std::sqrt(std::max(0.0, sq / n - r.mean * r.mean) / (n - 1));
  r.rmse = std::sqrt(err / n);
  return r;
}

}  // namespace ember
