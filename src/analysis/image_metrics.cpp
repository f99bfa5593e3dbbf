#include "analysis/image_metrics.h"

#include <fmt/format.h>

#include <cmath>

#include "scene/scene.h"

namespace ember {

ImageMetrics compareImages(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height)
    throw InputError(fmt::format("image sizes differ: {}x{} vs {}x{}", a.width, a.height, b.width, b.height));
  ImageMetrics m;
  double se = 0, rel = 0;
  size_t n = a.rgb.size() * 3;
  for (size_t i = 0; i < a.rgb.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      double x = a.rgb[i][c], y = b.rgb[i][c], d = x - y;
      m.meanA += x;
      m.meanB += y;
      se += d * d;
      rel += d * d / (y * y + 0.01);
      m.maxAbs = std::max(m.maxAbs, std::fabs(d));
    }
  if (n) {
    m.meanA /= double(n);
    m.meanB /= double(n);
    m.rmse = std::sqrt(se / double(n));
    m.relMse = rel / double(n);
  }
  return m;
}

}  // namespace ember

namespace ember {

double zTestFailFraction(const Image& a, const Image& b, double z, uint32_t block) {
  if (a.width != b.width || a.height != b.height)
    throw InputError(fmt::format("image sizes differ: {}x{} vs {}x{}", a.width, a.height, b.width, b.height));
  if (a.stdError.size() != a.rgb.size() || b.stdError.size() != b.rgb.size())
    throw InputError("the z-test needs both images to carry stderr channels (render with --error-channels)");
  block = std::max(block, 1u);
  double scale = 0;  // mean |B|: the image's scale for the rounding floor below
  for (const glm::vec3& v : b.rgb) scale += (std::fabs(v.x) + std::fabs(v.y) + std::fabs(v.z)) / 3.0;
  scale /= double(std::max<size_t>(b.rgb.size(), 1));
  size_t fails = 0, tiles = 0;
  for (uint32_t ty = 0; ty < a.height; ty += block)
    for (uint32_t tx = 0; tx < a.width; tx += block) {
      glm::dvec3 diff(0.0), var(0.0);
      double n = 0;
      for (uint32_t y = ty; y < std::min(ty + block, a.height); ++y)
        for (uint32_t x = tx; x < std::min(tx + block, a.width); ++x) {
          size_t i = size_t(y) * a.width + x;
          diff += glm::dvec3(a.rgb[i]) - glm::dvec3(b.rgb[i]);
          glm::dvec3 sa(a.stdError[i]), sb(b.stdError[i]);
          // A floor of float32 rounding (2^-20 of the value, and of 1e-6 of the
          // image's mean): where both estimates are deterministic (zero error,
          // e.g. the exact integrator against a line estimate that never
          // collided) they still differ by rounding, and near-black pixels by
          // flushed denormals.
          glm::dvec3 rounding = std::ldexp(1.0, -20) * glm::abs(glm::dvec3(b.rgb[i])) + glm::dvec3(1e-6 * scale);
          var += sa * sa + sb * sb + rounding * rounding;
          n += 1;
        }
      bool fail = false;
      for (int c = 0; c < 3; ++c) {
        double d = std::fabs(diff[c]) / n, s = std::sqrt(var[c]) / n;
        fail = fail || (s > 0 ? d > z * s : d > 0);
      }
      fails += fail;
      ++tiles;
    }
  return tiles ? double(fails) / double(tiles) : 0.0;
}

}  // namespace ember
