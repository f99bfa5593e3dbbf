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
