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

double zTestFailFraction(const Image& a, const Image& b, double z) {
  if (a.width != b.width || a.height != b.height)
    throw InputError(fmt::format("image sizes differ: {}x{} vs {}x{}", a.width, a.height, b.width, b.height));
  if (a.stdError.size() != a.rgb.size() || b.stdError.size() != b.rgb.size())
    throw InputError("the z-test needs both images to carry stderr channels (render with --error-channels)");
  size_t fails = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    bool fail = false;
    for (int c = 0; c < 3; ++c) {
      double d = std::fabs(double(a.rgb[i][c]) - double(b.rgb[i][c]));
      double s = std::hypot(double(a.stdError[i][c]), double(b.stdError[i][c]));
      fail = fail || (s > 0 ? d > z * s : d > 0);
    }
    fails += fail;
  }
  return a.rgb.empty() ? 0.0 : double(fails) / double(a.rgb.size());
}

}  // namespace ember
