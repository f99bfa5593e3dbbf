#include "volume/emission/blackbody.h"

#include <cmath>

#include "volume/emission/cie_1931.h"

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

glm::dvec3 xyzToLinearSrgb(const glm::dvec3& c) {
  return {3.2404542 * c.x - 1.5371385 * c.y - 0.4985314 * c.z, -0.9692660 * c.x + 1.8760108 * c.y + 0.0415560 * c.z,
          0.0556434 * c.x - 0.2040259 * c.y + 1.0572252 * c.z};
}

}  // namespace

glm::dvec3 pbrtBlackbodyRgb(double kelvin) {
  if (!(kelvin > 0.0)) return glm::dvec3(0.0);
  const Cie1931Table& cmf = cie1931Table();
  const double peak = planck(2.8977721e-3 / kelvin * 1e9, kelvin);
  glm::dvec3 xyz(0.0);
  for (double l = 360.0; l <= 830.0; l += 1.0) xyz += planck(l, kelvin) / peak * cmf.at(l);
  return xyzToLinearSrgb(xyz);
}

glm::vec3 blackbodyRgb(double kelvin) {
  glm::dvec3 c = blackbodyXyz(kelvin);
  glm::dvec3 rgb = xyzToLinearSrgb(c);
  // Low temperatures lie outside the sRGB gamut (negative blue): clamp, keeping luminance-ish order.
  return glm::vec3(glm::max(rgb, glm::dvec3(0.0)));
}

double blackbodyLuminance(double kelvin) { return blackbodyXyz(kelvin).y; }

glm::dvec3 cyclesBlackbodyColor(double t) {
  // Cycles' published fit (intern/cycles/kernel/tables.h, Blender 3.4): per band,
  // R and G = a / T + b T + c, B = ((a T + b) T + c) T + d.
  static const double r[7][3] = {{1.61919106e+03, -2.05010916e-03, 5.02995757e+00},
                                 {2.48845471e+03, -1.11330907e-03, 3.22621544e+00},
                                 {3.34143193e+03, -4.86551192e-04, 1.76486769e+00},
                                 {4.09461742e+03, -1.27446582e-04, 7.25731635e-01},
                                 {4.67028036e+03, 2.91258199e-05, 1.26703442e-01},
                                 {4.59509185e+03, 2.87495649e-05, 1.50345020e-01},
                                 {3.78717450e+03, 9.35907826e-06, 3.99075871e-01}};
  static const double g[7][3] = {{-4.88999748e+02, 6.04330754e-04, -7.55807526e-02},
                                 {-7.55994277e+02, 3.16730098e-04, 4.78306139e-01},
                                 {-1.02363977e+03, 1.20223470e-04, 9.36662319e-01},
                                 {-1.26571316e+03, 4.87340896e-06, 1.27054498e+00},
                                 {-1.42529332e+03, -4.01150431e-05, 1.43972784e+00},
                                 {-1.17554822e+03, -2.16378048e-05, 1.30408023e+00},
                                 {-5.00799571e+02, -4.59832026e-06, 1.09098763e+00}};
  static const double b[7][4] = {{5.96945309e-11, -4.85742887e-08, -9.70622247e-05, -4.07936148e-03},
                                 {2.40430366e-11, 5.55021075e-08, -1.98503712e-04, 2.89312858e-02},
                                 {-1.40949732e-11, 1.89878968e-07, -3.56632824e-04, 9.10767778e-02},
                                 {-3.61460868e-11, 2.84822009e-07, -4.93211319e-04, 1.56723440e-01},
                                 {-1.97075738e-11, 1.75359352e-07, -2.50542825e-04, -2.22783266e-02},
                                 {-1.61997957e-13, -1.64216008e-08, 3.86216271e-04, -7.38077418e-01},
                                 {6.72650283e-13, -2.73078809e-08, 4.24098264e-04, -7.52335691e-01}};
  if (t >= 12000.0) return {0.8262954810464208, 0.9945080501520986, 1.566307710274283};
  if (t < 800.0) return {5.413294490189271, -0.20319390035873933, -0.0822535242887164};
  const int i = t >= 6365.0 ? 6 : t >= 3315.0 ? 5 : t >= 1902.0 ? 4 : t >= 1449.0 ? 3 : t >= 1167.0 ? 2 : t >= 965.0 ? 1 : 0;
  return {r[i][0] / t + r[i][1] * t + r[i][2], g[i][0] / t + g[i][1] * t + g[i][2],
          ((b[i][0] * t + b[i][1]) * t + b[i][2]) * t + b[i][3]};
}

glm::dvec3 cyclesBlackbodyEmission(double kelvin, double intensity, const glm::dvec3& tint) {
  // Cycles skips a closure whose weight is at most CLOSURE_WEIGHT_CUTOFF (1e-5): an
  // intensity that small, and (intensity 1) temperatures below about 153 K.
  const double cutoff = 1e-5;
  if (!(kelvin > 0.0) || !(intensity > cutoff)) return glm::dvec3(0.0);
  const double t2 = kelvin * kelvin;
  const double sigma = 5.670373e-8 * 1e-6 / 3.14159265358979323846;  // Stefan-Boltzmann, as Cycles scales it
  const double power = sigma * ((1.0 - intensity) + intensity * t2 * t2);
  if (!(power > cutoff)) return glm::dvec3(0.0);
  return tint * power * cyclesBlackbodyColor(kelvin);  // negative channels kept, as Cycles keeps them
}

}  // namespace ember
