// Error metrics between two images of equal size.
#pragma once
#include "render/image.h"

namespace ember {

struct ImageMetrics {
  double meanA = 0, meanB = 0;  // over pixels and channels
  double rmse = 0;
  double relMse = 0;            // mean of (a-b)^2 / (b^2 + 0.01): the reference B in the denominator
  double maxAbs = 0;
};

// Throws InputError when the sizes differ.
ImageMetrics compareImages(const Image& a, const Image& b);

}  // namespace ember

namespace ember {

// Per-pixel z-test of two images that carry the standard error of their pixel means:
// a pixel fails when any channel has |a - b| > z * sqrt(se_a^2 + se_b^2). Pixels
// where both errors are 0 fail only if the values differ. Returns the
// fraction of pixels that fail. Each pixel's error has a floor of 2^-20 of B's
// value plus 1e-6 of B's mean, the rounding two deterministic estimates may
// differ by. With `block` > 1 the test runs on the means of
// block x block tiles instead (their errors combined), which makes the normal
// approximation hold for heavy-tailed estimators at low spp.
double zTestFailFraction(const Image& a, const Image& b, double z, uint32_t block = 1);

}  // namespace ember
