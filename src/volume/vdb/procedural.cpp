#include "volume/vdb/procedural.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Prune.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <glm/glm.hpp>

#include <cmath>
#include <unistd.h>
#include <fmt/format.h>

#include "io/exr.h"

namespace ember {
namespace {

uint32_t hash3(int x, int y, int z, uint32_t seed) {
  uint32_t h = uint32_t(x) * 0x8da6b343u ^ uint32_t(y) * 0xd8163841u ^ uint32_t(z) * 0xcb1ab31fu ^ seed * 0x9e3779b9u;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

// Value noise in [-1, 1] with quintic interpolation.
float valueNoise(float x, float y, float z, uint32_t seed) {
  int ix = int(std::floor(x)), iy = int(std::floor(y)), iz = int(std::floor(z));
  float fx = x - float(ix), fy = y - float(iy), fz = z - float(iz);
  auto q = [](float t) { return t * t * t * (t * (t * 6 - 15) + 10); };
  float ux = q(fx), uy = q(fy), uz = q(fz);
  float v = 0.0f;
  for (int k = 0; k < 8; ++k) {
    int dx = k & 1, dy = (k >> 1) & 1, dz = (k >> 2) & 1;
    float r = float(hash3(ix + dx, iy + dy, iz + dz, seed) >> 8) * (2.0f / 16777216.0f) - 1.0f;
    v += r * (dx ? ux : 1 - ux) * (dy ? uy : 1 - uy) * (dz ? uz : 1 - uz);
  }
  return v;
}

float fbm(float x, float y, float z, uint32_t seed, int octaves) {
  float s = 0.0f, a = 0.5f, f = 1.0f;
  for (int o = 0; o < octaves; ++o) {
    s += a * valueNoise(x * f, y * f, z * f, seed + uint32_t(o) * 101u);
    a *= 0.5f;
    f *= 2.03f;
  }
  return s;
}

float smoothstep(float e0, float e1, float x) {
  float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

void writeGrids(const std::filesystem::path& out, openvdb::GridPtrVec grids) {
  std::filesystem::path tmp = out.parent_path() / fmt::format(".{}.tmp{}", out.filename().string(), ::getpid());
  try {
    openvdb::io::File f(tmp.string());
    f.write(grids);
    f.close();
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw OutputError(fmt::format("{}: cannot write VDB ({})", out.string(), e.what()));
  }
  std::filesystem::rename(tmp, out);
}

}  // namespace

// The explosion's velocity as a pyro solver writes it: Houdini's "vel", a vec3
// grid in world units per second, at half the density's resolution (its own
// transform and topology, as solvers often write it), over the whole ball the
// smoke may reach (so the rim advects outward). Expansion (up to 6 units/s at
// the rim), a swirl about z (3 rad/s) and noise (1.5 units/s): at 24 fps a
// half-frame shutter streaks the rim over about 7 voxels of a 128^3 grid.
static openvdb::Vec3SGrid::Ptr explosionVelocity(const ExplosionParams& p, float densityVoxel) {
  const float voxel = 2.0f * densityVoxel;
  auto vel = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
  vel->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
  vel->setName("vel");
  vel->setVectorType(openvdb::VEC_INVARIANT);
  const int h = int(std::ceil(1.2f / voxel));
  tbb::enumerable_thread_specific<openvdb::Vec3STree::Ptr> local([] { return std::make_shared<openvdb::Vec3STree>(openvdb::Vec3s(0.0f)); });
  tbb::parallel_for(tbb::blocked_range<int>(-h, h + 1), [&](const tbb::blocked_range<int>& r) {
    openvdb::tree::ValueAccessor<openvdb::Vec3STree> a(*local.local());
    for (int k = r.begin(); k != r.end(); ++k)
      for (int j = -h; j <= h; ++j)
        for (int i = -h; i <= h; ++i) {
          const float x = float(i) * voxel, y = float(j) * voxel, z = float(k) * voxel;
          const float r2 = std::sqrt(x * x + y * y + z * z);
          if (r2 > 1.2f) continue;
          const float expand = 6.0f * std::min(r2, 1.0f) / std::max(r2, 1e-6f);
          const glm::vec3 v = expand * glm::vec3(x, y, z) + 3.0f * glm::vec3(-y, x, 0.0f) +
                              1.5f * glm::vec3(fbm(3.0f * x, 3.0f * y, 3.0f * z, p.seed + 41u, 2),
                                               fbm(3.0f * x, 3.0f * y, 3.0f * z, p.seed + 43u, 2),
                                               fbm(3.0f * x, 3.0f * y, 3.0f * z, p.seed + 47u, 2));
          a.setValue(openvdb::Coord(i, j, k), openvdb::Vec3s(v.x, v.y, v.z));
        }
  });
  for (auto& t : local) vel->tree().merge(*t);
  return vel;
}

void writeExplosionVdb(const std::filesystem::path& out, const ExplosionParams& p) {
  openvdb::initialize();
  const int n = p.resolution;
  const float voxel = 2.4f / float(n);  // the cube [-1.2, 1.2]^3 in world units
  auto density = openvdb::FloatGrid::create(0.0f);
  auto temperature = openvdb::FloatGrid::create(0.0f);
  auto xf = openvdb::math::Transform::createLinearTransform(voxel);
  density->setTransform(xf);
  temperature->setTransform(xf->copy());
  density->setName("density");
  temperature->setName("temperature");
  density->setGridClass(openvdb::GRID_FOG_VOLUME);
  // Finer turbulence for big volumes, so that at 1024^3 and up the smoke has
  // detail at the scale of a few voxels (at most 3 extra octaves, each half the size).
  const int fineOctaves = n >= 512 ? std::min(3, int(std::log2(float(n) / 256.0f))) : 0;
  const int h = n / 2;
  auto floor8 = [](int v) { return v >= 0 ? v / 8 : -((-v + 7) / 8); };
  // Leaf-aligned slabs of 8 voxels in z, in parallel: each thread fills its own
  // trees (disjoint leaves), merged at the end. 8^3 blocks that lie wholly
  // beyond the largest radius the displacement reaches (0.78 + 0.22 * 0.9375
  // + 0.06 < 1.05) are skipped: their voxels would write nothing.
  using Trees = std::pair<openvdb::FloatTree::Ptr, openvdb::FloatTree::Ptr>;
  tbb::enumerable_thread_specific<Trees> local(
      [] { return Trees(std::make_shared<openvdb::FloatTree>(0.0f), std::make_shared<openvdb::FloatTree>(0.0f)); });
  const float halfDiagonal = std::sqrt(3.0f) * 4.0f * voxel;
  tbb::parallel_for(tbb::blocked_range<int>(floor8(-h), floor8(n - h - 1) + 1), [&](const tbb::blocked_range<int>& r) {
    Trees& t = local.local();
    openvdb::tree::ValueAccessor<openvdb::FloatTree> da(*t.first), ta(*t.second);
    for (int bz = r.begin(); bz != r.end(); ++bz)
      for (int by = floor8(-h); by <= floor8(n - h - 1); ++by)
        for (int bx = floor8(-h); bx <= floor8(n - h - 1); ++bx) {
          const glm::vec3 centre = (glm::vec3(bx, by, bz) * 8.0f + 3.5f) * voxel;
          if (glm::length(centre) - halfDiagonal >= 1.05f) continue;
          for (int k = std::max(-h, bz * 8); k < std::min(n - h, bz * 8 + 8); ++k)
            for (int j = std::max(-h, by * 8); j < std::min(n - h, by * 8 + 8); ++j)
              for (int i = std::max(-h, bx * 8); i < std::min(n - h, bx * 8 + 8); ++i) {
                float x = float(i) * voxel, y = float(j) * voxel, z = float(k) * voxel;
                float r = std::sqrt(x * x + y * y + z * z);
                if (r > 1.2f) continue;
                // Billowing surface: large-scale displacement plus finer detail.
                float disp = 0.22f * fbm(2.2f * x, 2.2f * y, 2.2f * z, p.seed, 4);
                float radius = 0.78f + disp;
                float inside = smoothstep(radius + 0.06f, radius - 0.04f, r);
                if (inside <= 0.0f) continue;
                float detail = 0.5f + 0.5f * fbm(6.0f * x, 6.0f * y, 6.0f * z, p.seed + 17u, 3);
                if (fineOctaves > 0)
                  detail = std::clamp(detail + 0.3f * fbm(48.0f * x, 48.0f * y, 48.0f * z, p.seed + 29u, fineOctaves), 0.0f, 1.0f);
                // Thin hot core, denser smoky rim.
                float rim = smoothstep(0.25f * radius, 0.9f * radius, r);
                float d = inside * (0.15f + 0.85f * rim) * (0.4f + 0.9f * detail);
                float heat = std::sqrt(std::clamp(1.0f - r / (0.95f * radius), 0.0f, 1.0f));
                float temp = 3000.0f * heat * (0.7f + 0.4f * detail);
                if (p.blender) temp *= 1e-3f;  // Blender: relative to its Temperature socket's 1000 K
                openvdb::Coord c(i, j, k);
                if (d > 1e-4f) da.setValue(c, d);
                if (temp > (p.blender ? 1e-3f : 1.0f)) ta.setValue(c, temp);
              }
        }
  });
  for (Trees& t : local) {
    density->tree().merge(*t.first);
    temperature->tree().merge(*t.second);
  }
  openvdb::tools::prune(density->tree());
  openvdb::tools::prune(temperature->tree());
  openvdb::GridPtrVec grids{density, temperature};
  if (p.velocity) {
    grids.push_back(explosionVelocity(p, voxel));
    if (p.blender) grids.back()->setName("velocity");
  }
  writeGrids(out, grids);
}

void writeBoxVdb(const std::filesystem::path& out, const BoxParams& p) {
  openvdb::initialize();
  auto density = openvdb::FloatGrid::create(0.0f);
  auto emission = openvdb::FloatGrid::create(0.0f);
  auto xf = openvdb::math::Transform::createLinearTransform(p.voxelSize);
  density->setTransform(xf);
  emission->setTransform(xf->copy());
  density->setName("density");
  emission->setName("emission");
  openvdb::CoordBBox box(openvdb::Coord(0), openvdb::Coord(p.size - 1));
  density->tree().denseFill(box, p.density, true);
  emission->tree().denseFill(box, p.emission, true);
  writeGrids(out, {density, emission});
}

}  // namespace ember
