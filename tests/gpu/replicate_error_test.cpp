// Error estimates from replicates (issue 30, analysis/replicate_error.h): the
// film's two replicates estimate the variance of every pixel's mean, so their
// pooled estimate of the image's squared relative error must match the true
// squared error against a long render of another seed, within 4 standard
// errors computed from the pixels' own spread; with the pixel jitter on and
// the exact integrator, the case where two nets of one sequence overstated it
// 2.5x. Negative control: one sequence (replicates 1) split by sample parity
// is off by far more than the tolerance (measured 125x in e: samples 2j and
// 2j + 1 of one (0,2)-sequence lie in opposite halves of the pixel).
#include <fmt/format.h>

#include <cmath>
#include <iostream>

#include <glm/gtc/matrix_transform.hpp>

#include "analysis/replicate_error.h"
#include "render/film_sums.h"
#include "support/gpu_fixture.h"
#include "volume/bricks/brick_grid.h"

using namespace ember;
using ember::test::GpuTest;

namespace {

BrickGrid blob() { return test::blobVolume(EMBER_STORAGE_FLOAT); }

RenderSettings settings(uint32_t estimator, uint32_t seed, uint32_t replicates) {
  RenderSettings s;
  s.width = 64;
  s.height = 64;
  s.camera.position = {1.0f, 1.2f, 3.2f};
  s.camera.lookAt = {1.0f, 1.0f, 1.0f};
  s.estimator = estimator;
  s.seed = seed;
  s.replicates = replicates;
  s.pixelJitter = true;
  return s;
}

std::vector<gpu::FilmPixel> render(const BrickGrid& g, const RenderSettings& s, uint32_t spp) {
  Renderer r(test::gpuContext(), g, s);
  r.renderSamples(0, spp);
  return r.film();
}

// Sums over pixels of a term and its square: the mean and its standard error.
struct Pooled {
  double sum = 0, sumSq = 0, n = 0;
  void add(double x) { sum += x, sumSq += x * x, n += 1; }
  double mean() const { return sum / n; }
  double se2() const { return std::max(0.0, (sumSq / n - mean() * mean()) / (n - 1)); }  // squared standard error of the mean
};

struct Comparison {
  double estimated, trueError, sigma;  // squared relative errors, and the standard error of their difference
};

// Every pixel weighs 1 / (Y_ref + f)^2 in both; the true squared error loses
// the reference's own variance (its replicates' estimate: another seed, independent).
Comparison compare(const std::vector<gpu::FilmPixel>& film, const std::vector<gpu::FilmPixel>& ref) {
  const double f = filmErrorFloor(ref);
  Pooled est, tru;
  for (size_t p = 0; p < film.size(); ++p) {
    const double w = 1.0 / std::pow(std::max(filmLuminance(ref[p]), 0.0) + f, 2.0);
    const double d = filmLuminance(film[p]) - filmLuminance(ref[p]);
    est.add(w * replicateVariance(film[p]));
    tru.add(w * (d * d - replicateVariance(ref[p])));
  }
  return {est.mean(), tru.mean(), std::sqrt(est.se2() + tru.se2())};
}

}  // namespace

TEST_F(GpuTest, ReplicatesEstimateTheTrueErrorUnderQmc) {
  const BrickGrid g = blob();
  for (uint32_t estimator : {EMBER_ESTIMATOR_EXACT, EMBER_ESTIMATOR_COMBINED}) {
    const std::vector<gpu::FilmPixel> ref = render(g, settings(estimator, 77, EMBER_REPLICATES), 1024);
    for (uint32_t spp : {16u, 64u}) {
      const Comparison c = compare(render(g, settings(estimator, 5, EMBER_REPLICATES), spp), ref);
      std::cerr << fmt::format("estimator {} at {} spp: estimated e^2 {:.4g}, true {:.4g} (ratio of e {:.3f}), sigma {:.2g}\n",
                               estimator, spp, c.estimated, c.trueError, std::sqrt(c.estimated / c.trueError), c.sigma);
      EXPECT_GT(c.trueError, 3.0 * c.sigma) << "the true error must be resolved for the comparison to mean anything";
      EXPECT_LE(std::abs(c.estimated - c.trueError), 4.0 * c.sigma) << "estimator " << estimator << " at " << spp << " spp";
    }
  }
  // Negative control: one sequence, split by parity, overstates the exact integrator's error.
  const std::vector<gpu::FilmPixel> ref = render(g, settings(EMBER_ESTIMATOR_EXACT, 77, EMBER_REPLICATES), 1024);
  const Comparison c = compare(render(g, settings(EMBER_ESTIMATOR_EXACT, 5, 1), 64), ref);
  std::cerr << fmt::format("one sequence: estimated e^2 {:.4g}, true {:.4g} (ratio of e {:.3f})\n", c.estimated, c.trueError,
                           std::sqrt(c.estimated / c.trueError));
  EXPECT_GT(std::abs(c.estimated - c.trueError), 4.0 * c.sigma);
}
