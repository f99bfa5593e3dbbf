// Procedural volumes written as OpenVDB files (for `ember mkvol`, scenes and tests).
#pragma once
#include <cstdint>
#include <filesystem>

namespace ember {

struct ExplosionParams {
  int resolution = 128;      // voxels across the bounding cube
  uint32_t seed = 7;
  bool velocity = true;      // also a "vel" grid (Houdini's name), at half the resolution
  // As Blender's fluid cache writes it: temperature relative to 1000 K (Kelvin / 1000)
  // and the velocity grid named "velocity" (for volume.convention "blender").
  bool blender = false;
};

// Noise-displaced sphere of radius ~1 world unit centred at the origin: grids
// "density" (thin hot core, denser smoky rim) and "temperature" (kelvin, hot core
// ~3000 K falling to 0 at the rim), and "vel" (world units per second: expansion,
// a swirl about z and noise) at half the resolution.
void writeExplosionVdb(const std::filesystem::path& out, const ExplosionParams& p);

struct BoxParams {
  int size = 16;             // voxels per side, index [0, size)
  float voxelSize = 1.0f / 16.0f;
  float density = 1.0f;
  float emission = 1.0f;
};

// Homogeneous box: grids "density" and "emission" constant over [0, size)^3.
void writeBoxVdb(const std::filesystem::path& out, const BoxParams& p);

}  // namespace ember
