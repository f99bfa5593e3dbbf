// The CIE 1931 2-degree colour matching functions as tabulated by the CIE (5 nm,
// 360..830 nm), read from Debian's colord-data (/usr/share/colord/cmf/CIE1931-2deg-XYZ.cmf;
// EMBER_CIE_1931_CMF names another copy). pbrt-v4 integrates its spectra against
// the CIE's table: ember's analytic fit (blackbody.cpp) differs from it by up to 7%
// in a fire's green at 1000 K (docs/design.md, "Conventions"), so pbrt's law uses this.
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace ember {

struct Cie1931Table {
  double startNm = 360.0, stepNm = 5.0;
  std::vector<glm::dvec3> xyz;  // x-bar, y-bar, z-bar at startNm + k stepNm
  // Linear interpolation between the tabulated wavelengths; 0 outside the table.
  glm::dvec3 at(double nm) const;
};

// Read once per process; throws std::runtime_error (one line naming the file and what
// is wrong, or the package to install) when the table is missing or malformed.
const Cie1931Table& cie1931Table();
// Parses the colord CMF text (tests feed it damaged copies).
Cie1931Table parseCie1931Cmf(const std::string& text, const std::string& where);

}  // namespace ember
