#include "volume/blackbody.h"

#include <cmath>

namespace ember {
namespace {

double lobe(double lambda, double mu, double s1, double s2) {
  double t = (lambda - mu) / (lambda < mu ? s1 : s2);
  return std::exp(-0.5 * t * t);
}

glm::dvec3 cie(double l) {
  double x = 1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) - 0.065 * lobe(l, 501.1, 20.4, 26.2);
  double y = 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
  double z = 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
  return {x, y, z};
}

// Planck spectral radiance, wavelength in nm, W / (sr m^2 nm).
double planck(double nm, double kelvin) {
  const double h = 6.62607015e-34, c = 2.99792458e8, k = 1.380649e-23;
  double l = nm * 1e-9;
  return 2.0 * h * c * c / (l * l * l * l * l) / std::expm1(h * c / (l * k * kelvin)) * 1e-9;
}

glm::dvec3 blackbodyXyz(double kelvin) {
  glm::dvec3 xyz(0.0);
  if (!(kelvin > 0.0)) return xyz;
  for (double l = 360.0; l <= 830.0; l += 1.0) xyz += planck(l, kelvin) * cie(l);
  return xyz;
}

}  // namespace

glm::vec3 blackbodyRgb(double kelvin) {
  glm::dvec3 c = blackbodyXyz(kelvin);
  glm::dvec3 rgb(3.2404542 * c.x - 1.5371385 * c.y - 0.4985314 * c.z,
                 -0.9692660 * c.x + 1.8760108 * c.y + 0.0415560 * c.z,
                 0.0556434 * c.x - 0.2040259 * c.y + 1.0572252 * c.z);
  // Low temperatures lie outside the sRGB gamut (negative blue): clamp, keeping luminance-ish order.
  return glm::vec3(glm::max(rgb, glm::dvec3(0.0)));
}

double blackbodyLuminance(double kelvin) { return blackbodyXyz(kelvin).y; }

}  // namespace ember
