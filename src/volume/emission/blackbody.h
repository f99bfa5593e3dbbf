// Blackbody emission laws, one per convention (docs/design.md, "Emission conventions"):
// - ember's: Planck's law integrated against the CIE 1931 colour matching functions
//   (the analytic multi-lobe fit of Wyman, Sloan and Shirley, JCGT 2013), converted to
//   linear sRGB (Rec. 709 primaries), normalised by the scene to a reference temperature;
// - Cycles' (Blender's Principled Volume): its piecewise rational / cubic fit of the
//   blackbody's Rec. 709 colour (luminance about 1) times the Stefan-Boltzmann law;
// - pbrt-v4's: each temperature's spectrum normalised to its own peak.
#pragma once
#include <glm/glm.hpp>

namespace ember {

// Linear sRGB of a blackbody at `kelvin`, in arbitrary but consistent units; 0 for kelvin <= 0.
glm::vec3 blackbodyRgb(double kelvin);
// Luminance (CIE Y) in the same units.
double blackbodyLuminance(double kelvin);

// Cycles 3.4's Rec. 709 colour of a blackbody (svm_math_blackbody_color_rec709): a fit
// over 800..12000 K, held at its ends outside; luminance about 1. G and B are negative
// below about 950 K and 1900 K (a colour outside Rec. 709), as Cycles returns them.
glm::dvec3 cyclesBlackbodyColor(double kelvin);

// What Cycles' Principled Volume emits per unit length from its blackbody at `kelvin`:
// tint x (5.670373e-14 / pi) x mix(1, T^4, intensity) x colour(T), with the colour's
// negative G and B kept, as the Principled Volume keeps them (docs/design.md measures
// what clamping them would change). 0 for kelvin <= 0, and below Cycles' closure cutoff.
glm::dvec3 cyclesBlackbodyEmission(double kelvin, double intensity, const glm::dvec3& tint);

// pbrt-v4's BlackbodySpectrum(T) (Planck's law divided by its own peak, Wien's
// lambda_max = 2.8977721e-3 m K / T) seen by its default film: XYZ = the integral of the
// spectrum against the CIE 1931 matching functions (the CIE's table, volume/emission/cie_1931.h,
// as pbrt's) over 360..830 nm at 1 nm, then linear sRGB. Not divided by the CIE Y integral (106.856895): pbrt's
// PixelSensor::ToSensorRGB does not divide, and its media normalise only an `Le`
// spectrum (by its photometric value), never the temperature's blackbody (measured
// against pbrt-v4: docs/design.md, "Conventions"). Negative channels kept, as pbrt's
// film keeps them. 0 for kelvin <= 0.
glm::dvec3 pbrtBlackbodyRgb(double kelvin);

}  // namespace ember
