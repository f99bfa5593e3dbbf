// Exact radiance of emission-absorption volumes along single rays, in double,
// for the hard-case tests: the brick grid's decoded voxels (what the shaders
// read, after quantisation) integrated along a ray with the shaders' filters.
// Nearest: closed form per voxel piece. Trilinear: along a ray the field is a
// cubic in each cell between voxel centres; optical depth by 2-point Gauss
// (exact for cubics), emission by 4-point Gauss over sub-pieces of optical
// depth <= 1/32, far below float error.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "render/renderer.h"
#include "support/gpu_fixture.h"
#include "volume/bricks/brick_grid.h"

namespace ember::test {

struct RayReference {
  double radiance = 0.0;      // channel 0: emission seen through the volume plus background * transmittance
  double opticalDepth = 0.0;  // along the whole ray (the part before an early stop, see below)
  uint32_t pieces = 0;        // cell pieces the ray crosses: the float evaluation rounds a few times per piece
  // How far the radiance moves when the ray's origin and direction move by a
  // few float roundings (8 ulp) across the ray: what a float ray can differ by.
  double floatSensitivity = 0.0;
};

// `dir` is a unit world direction; the ray starts at `origin` (inside or outside the grid).
// Integration stops once what the rest of the ray could add is below 1e-13 of what it has.
RayReference referenceRadiance(const BrickGrid& grid, uint32_t filter, glm::dvec3 origin, glm::dvec3 dir,
                               double background = 0.0);

// The primary ray through the centre of pixel (x, y), as generate_camera_rays computes it
// (float) for a film without pixel jitter.
void pixelCentreRay(const RenderSettings& s, uint32_t x, uint32_t y, glm::dvec3& origin, glm::dvec3& dir);

// referenceRadiance for the centre of every pixel (row-major), settings.filter, with floatSensitivity.
std::vector<RayReference> referenceImage(const BrickGrid& grid, const RenderSettings& s, double background = 0.0);

// Float rounding of one sample: 16 roundings of 2^-24 per cell piece the ray crosses.
constexpr double kFloatRounding = 16.0 / (1 << 24);

// Mean over pixels of channel 0, and its standard error from the pixels' own variances.
MeanAndError imageMean(const Renderer& r);

// Mean of a reference image and the float rounding a render of it may differ by.
struct ReferenceMean {
  double mean = 0, rounding = 0;
};
ReferenceMean referenceMean(const std::vector<RayReference>& ref);

}  // namespace ember::test
