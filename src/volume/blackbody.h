// Blackbody emission colour: Planck's law integrated against the CIE 1931
// colour matching functions (the analytic multi-lobe fit of Wyman, Sloan and
// Shirley, JCGT 2013), converted to linear sRGB (Rec. 709 primaries).
#pragma once
#include <glm/glm.hpp>

namespace ember {

// Linear sRGB of a blackbody at `kelvin`, in arbitrary but consistent units; 0 for kelvin <= 0.
glm::vec3 blackbodyRgb(double kelvin);
// Luminance (CIE Y) in the same units.
double blackbodyLuminance(double kelvin);

}  // namespace ember
