#include "support/gpu_fixture.h"

#include <cmath>

namespace ember::test {

const vkx::Context& gpuContext() {
  static vkx::Context ctx;
  return ctx;
}

double filmMean(const Renderer& r) {
  const std::vector<gpu::FilmPixel> filmSums = r.film();
  const gpu::FilmPixel* f = filmSums.data();
  size_t n = size_t(r.settings().width) * r.settings().height;
  double sum = 0, count = 0;
  for (size_t i = 0; i < n; ++i) {
    sum += f[i].sum[0];
    count += f[i].samples;
  }
  return sum / count;
}

MeanAndError meanOfRuns(const std::vector<double>& runs) {
  MeanAndError m;
  const double n = double(runs.size());
  for (double x : runs) m.mean += x / n;
  double var = 0;
  for (double x : runs) var += (x - m.mean) * (x - m.mean);
  m.standardError = std::sqrt(var / (n - 1) / n);
  return m;
}

void dropVacuumEmissionFlags(BrickGrid& grid) {
  for (auto& h : grid.table.headers) h.active_box &= glm::uvec2(~EMBER_BRICK_VACUUM_EMISSION);
  grid.stats.bricksVacuumEmission[0] = grid.stats.bricksVacuumEmission[1] = 0;
}

}  // namespace ember::test
