#include "volume/emission/cie_1931.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ember {

glm::dvec3 Cie1931Table::at(double nm) const {
  const double f = (nm - startNm) / stepNm;
  if (xyz.empty() || f < 0.0 || f > double(xyz.size() - 1)) return glm::dvec3(0.0);
  const size_t i = std::min(size_t(f), xyz.size() - 2);
  const double t = f - double(i);
  return xyz[i] * (1.0 - t) + xyz[i + 1] * t;
}

Cie1931Table parseCie1931Cmf(const std::string& text, const std::string& where) {
  auto fail = [&](const std::string& what) { throw std::runtime_error(fmt::format("{}: {}", where, what)); };
  auto keyword = [&](const std::string& k) {
    const size_t p = text.find("\n" + k);
    if (p == std::string::npos) fail(fmt::format("no {} (not a colord CMF file)", k));
    std::istringstream in(text.substr(p + 1 + k.size()));
    double v = 0;
    if (!(in >> v) || !std::isfinite(v)) fail(fmt::format("{} is not a number", k));
    return v;
  };
  Cie1931Table t;
  t.startNm = keyword("SPECTRAL_START_NM");
  const double end = keyword("SPECTRAL_END_NM");
  const double bands = keyword("SPECTRAL_BANDS");
  if (!(bands >= 2 && bands <= 10000 && end > t.startNm)) fail("SPECTRAL_BANDS / _END_NM out of range");
  const size_t n = size_t(bands);
  t.stepNm = (end - t.startNm) / double(n - 1);
  const size_t a = text.find("\nBEGIN_DATA\n");  // not BEGIN_DATA_FORMAT
  const size_t b = a == std::string::npos ? a : text.find("\nEND_DATA", a + 1);
  if (a == std::string::npos || b == std::string::npos) fail("no BEGIN_DATA .. END_DATA");
  std::istringstream in(text.substr(a + 12, b - a - 12));
  t.xyz.assign(n, glm::dvec3(0.0));
  for (int c = 0; c < 3; ++c)
    for (size_t k = 0; k < n; ++k) {
      double v = 0;
      if (!(in >> v) || !std::isfinite(v) || v < 0.0)
        fail(fmt::format("set {} of 3 has {} valid values of {}", c + 1, k, n));
      t.xyz[k][c] = v;
    }
  // The CIE's y-bar peaks at 1 (555 nm): a check that this is the 1931 table in its units.
  double peak = 0;
  for (const glm::dvec3& v : t.xyz) peak = std::max(peak, v.y);
  if (std::fabs(peak - 1.0) > 1e-3) fail(fmt::format("y-bar peaks at {}, not 1 (not the CIE 1931 table)", peak));
  return t;
}

const Cie1931Table& cie1931Table() {
  static std::once_flag once;
  static Cie1931Table table;
  static std::string error;
  std::call_once(once, [] {
    const char* env = std::getenv("EMBER_CIE_1931_CMF");
    const std::string path = env && *env ? env : "/usr/share/colord/cmf/CIE1931-2deg-XYZ.cmf";
    std::ifstream f(path, std::ios::binary);
    if (!f) {
      error = fmt::format("{}: cannot read the CIE 1931 colour matching functions (pbrt's blackbody needs them: "
                          "apt-get install colord-data, or EMBER_CIE_1931_CMF)", path);
      return;
    }
    std::stringstream s;
    s << f.rdbuf();
    try {
      table = parseCie1931Cmf(s.str(), path);
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  if (!error.empty()) throw std::runtime_error(error);
  return table;
}

}  // namespace ember
