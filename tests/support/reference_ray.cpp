#include "support/reference_ray.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "render/camera.h"

namespace ember::test {

namespace {

constexpr double kFar = std::numeric_limits<double>::infinity();

// Trilinear (sigma_t, k_e.r) inside the cell whose low corner is `base`, from its 8 decoded corners.
struct Cell {
  glm::dvec3 base;
  glm::dvec2 corner[8];
  // `region`: the brick whose region holds the piece; its block is what the shaders read.
  Cell(const BrickGrid& g, glm::ivec3 region, glm::ivec3 b) : base(b) {
    for (int k = 0; k < 8; ++k) {
      glm::dvec4 v(g.voxelThrough(region, b + glm::ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1)));
      corner[k] = glm::dvec2(v.x, v.y);
    }
  }
  glm::dvec2 at(glm::dvec3 p) const {
    glm::dvec3 f = p - base;
    glm::dvec2 s(0.0);
    for (int k = 0; k < 8; ++k)
      s += ((k & 1) ? f.x : 1 - f.x) * ((k & 2) ? f.y : 1 - f.y) * ((k & 4) ? f.z : 1 - f.z) * corner[k];
    return s;
  }
};

}  // namespace

RayReference referenceRadiance(const BrickGrid& g, uint32_t filter, glm::dvec3 origin, glm::dvec3 dir, double background) {
  const glm::dmat4 m(g.info.index_from_world);
  const glm::dvec3 o = glm::dvec3(m * glm::dvec4(origin, 1.0)), d = glm::dvec3(m * glm::dvec4(dir, 0.0));
  const glm::dvec3 lo(g.info.bounds_min), hi(g.info.bounds_max);
  // Clip to the brick table's box (the field is zero outside it).
  double t0 = 0.0, t1 = kFar;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < lo[a] || o[a] > hi[a]) t1 = -1.0;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  }
  RayReference r;
  double T = 1.0;
  const double keMax = std::max(1e-300, double(g.stats.maxValue[1]));
  if (t0 < t1) {
    // Cells of the lattice: voxels [v-0.5, v+0.5] (nearest) or [v, v+1] between centres (trilinear).
    const double offset = filter == EMBER_FILTER_NEAREST ? 0.5 : 0.0;
    double t = t0;
    while (t < t1) {
      // The cell holding the midpoint of the next piece: find the piece end from the entry point.
      glm::dvec3 p = o + t * d;
      glm::dvec3 cell;
      double tEnd = t1;
      for (int a = 0; a < 3; ++a) {
        double q = p[a] + offset;
        double c = std::floor(q);
        if (d[a] > 0.0) {
          if (q - c >= 1.0 - 1e-12) c += 1.0;  // on a boundary moving up: the next cell
          tEnd = std::min(tEnd, t + (c + 1.0 - q) / d[a]);
        } else if (d[a] < 0.0) {
          if (q - c <= 1e-12) c -= 1.0;        // on a boundary moving down: the cell below
          tEnd = std::min(tEnd, t + (c - q) / d[a]);
        }
        cell[a] = c;
      }
      // Trilinear pieces also end at brick regions' faces (8k - 0.5): each region
      // reads its own block, whose apron decodes in its own quantisation range.
      if (filter != EMBER_FILTER_NEAREST)
        for (int a = 0; a < 3; ++a) {
          const double q = (p[a] + 0.5) / 8.0;
          double c = std::floor(q);
          if (d[a] > 0.0) {
            if (q - c >= 1.0 - 1e-12) c += 1.0;
            tEnd = std::min(tEnd, t + 8.0 * (c + 1.0 - q) / d[a]);
          } else if (d[a] < 0.0) {
            if (q - c <= 1e-12) c -= 1.0;
            tEnd = std::min(tEnd, t + 8.0 * (c - q) / d[a]);
          }
        }
      tEnd = std::max(tEnd, t + 1e-12 * std::max(1.0, std::fabs(t)));  // always progress
      tEnd = std::min(tEnd, t1);
      const double len = tEnd - t;
      ++r.pieces;
      if (filter == EMBER_FILTER_NEAREST) {
        glm::dvec3 mid = o + 0.5 * (t + tEnd) * d;
        glm::dvec4 v(g.voxel(glm::ivec3(glm::floor(mid + 0.5))));
        double s = v.x, e = v.y;
        r.radiance += T * (s > 0.0 ? e / s * -std::expm1(-s * len) : e * len);
        r.opticalDepth += s * len;
        T *= std::exp(-s * len);
      } else {
        // Sub-pieces of optical depth <= 1/32.
        const glm::dvec3 mid = o + 0.5 * (t + tEnd) * d;
        const glm::ivec3 region(glm::floor((mid + 0.5) / 8.0));
        const Cell c3(g, region, glm::ivec3(cell));
        double sMax = 0.0;
        for (const glm::dvec2& v : c3.corner) sMax = std::max(sMax, v.x);
        const double g2[2] = {-1.0 / std::sqrt(3.0), 1.0 / std::sqrt(3.0)};
        const double x4[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
        const double w4[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
        auto sigmaAt = [&](double tt) { return c3.at(o + tt * d).x; };
        auto depth = [&](double a, double b) {  // exact for the cubic sigma_t(t)
          double h = 0.5 * (b - a), c = 0.5 * (a + b);
          return h * (sigmaAt(c + h * g2[0]) + sigmaAt(c + h * g2[1]));
        };
        double tau = 0.0;  // optical depth from t
        // Sub-piece length from sigma_t at its start and a bound on its slope along
        // the ray (each axis' derivative is at most sMax per index unit).
        const double slope = sMax * (std::fabs(d.x) + std::fabs(d.y) + std::fabs(d.z));
        for (double a = t; a < tEnd;) {
          double sa = std::max(0.0, sigmaAt(a)), step = tEnd - a;
          if (slope > 0.0) step = std::min(step, (-sa + std::sqrt(sa * sa + slope / 16.0)) / slope);
          else if (sa > 0.0) step = std::min(step, 1.0 / (32.0 * sa));
          double b = std::min(tEnd, a + std::max(step, 1e-15 * std::max(1.0, std::fabs(a))));
          double h = 0.5 * (b - a), c = 0.5 * (a + b);
          for (int k = 0; k < 4; ++k) {
            double x = c + h * x4[k];
            r.radiance += T * std::exp(-(tau + depth(a, x))) * c3.at(o + x * d).y * h * w4[k];
          }
          tau += depth(a, b);
          a = b;
          if (T * std::exp(-tau) * keMax * (t1 - b) < 1e-13 * r.radiance) break;
        }
        r.opticalDepth += tau;
        T *= std::exp(-tau);
      }
      t = tEnd;
      if (T == 0.0 || (r.radiance > 0.0 && T * keMax * (t1 - t) < 1e-13 * r.radiance)) break;
    }
  }
  r.radiance += T * background;
  return r;
}

void pixelCentreRay(const RenderSettings& s, uint32_t x, uint32_t y, glm::dvec3& origin, glm::dvec3& dir) {
  gpu::CameraParams c = makeCameraParams(s.camera, s.width, s.height);
  float sx = 2.0f * (float(x) + 0.5f) / float(s.width) - 1.0f;
  float sy = 1.0f - 2.0f * (float(y) + 0.5f) / float(s.height);
  if (c.projection == EMBER_PROJECTION_ORTHOGRAPHIC) {
    origin = glm::dvec3(c.position + c.ortho_half_height * (sx * c.aspect * c.right + sy * c.up));
    dir = glm::dvec3(c.forward);
  } else {
    origin = glm::dvec3(c.position);
    dir = glm::dvec3(glm::normalize(c.forward + c.tan_half_fov * (sx * c.aspect * c.right + sy * c.up)));
  }
  dir = glm::normalize(dir);
}

std::vector<RayReference> referenceImage(const BrickGrid& grid, const RenderSettings& s, double background) {
  std::vector<RayReference> out;
  out.reserve(size_t(s.width) * s.height);
  for (uint32_t y = 0; y < s.height; ++y)
    for (uint32_t x = 0; x < s.width; ++x) {
      glm::dvec3 o, d;
      pixelCentreRay(s, x, y, o, d);
      RayReference r = referenceRadiance(grid, s.filter, o, d, background);
      // Two directions across the ray; origin error relative to its size and the volume's.
      glm::dvec3 a = glm::normalize(glm::cross(d, std::fabs(d.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
      glm::dvec3 b = glm::cross(d, a);
      const double ulp = 8.0 * std::ldexp(1.0, -24);
      const glm::dvec3 extent = glm::dvec3(grid.info.world_from_index * glm::vec4(glm::vec3(grid.info.bounds_max - grid.info.bounds_min), 0.0f));
      const double eo = ulp * (std::max({std::fabs(o.x), std::fabs(o.y), std::fabs(o.z)}) + glm::length(extent));
      for (glm::dvec3 e : {a, -a, b, -b}) {
        double moved = std::max(std::fabs(referenceRadiance(grid, s.filter, o + eo * e, d, background).radiance - r.radiance),
                                std::fabs(referenceRadiance(grid, s.filter, o, glm::normalize(d + ulp * e), background).radiance - r.radiance));
        r.floatSensitivity = std::max(r.floatSensitivity, moved);
      }
      out.push_back(r);
    }
  return out;
}

MeanAndError imageMean(const Renderer& r) {
  Image img = r.readImage();
  MeanAndError m;
  double var = 0;
  for (size_t i = 0; i < img.rgb.size(); ++i) {
    m.mean += img.rgb[i][0];
    var += double(img.stdError[i][0]) * img.stdError[i][0];
  }
  m.mean /= double(img.rgb.size());
  m.standardError = std::sqrt(var) / double(img.rgb.size());
  return m;
}

ReferenceMean referenceMean(const std::vector<RayReference>& ref) {
  ReferenceMean m;
  for (const RayReference& r : ref) {
    m.mean += r.radiance;
    m.rounding += kFloatRounding * r.pieces * r.radiance + r.floatSensitivity;
  }
  m.mean /= double(ref.size());
  m.rounding /= double(ref.size());
  return m;
}

}  // namespace ember::test
