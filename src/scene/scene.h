// The scene file (JSON), validated at load. Every key, its type, default and
// valid range is documented in scene.cpp next to the code that parses it.
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/motion.h"
#include "shared/bindings.h"

namespace ember {

// Bad input: the message names the file and the field ("scene.json: film.width = 0, must be ...").
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CameraSpec {
  glm::vec3 position{0, 0, 5};
  glm::vec3 lookAt{0, 0, 0};
  glm::vec3 up{0, 1, 0};
  float fovDeg = 35.0f;
  uint32_t projection = EMBER_PROJECTION_PERSPECTIVE;
  float orthoHeight = 2.0f;  // world units, orthographic only
  glm::vec2 shutter{0.0f};   // [open, close] in frames (scene/motion.h); open == close: no motion blur
};

// Auto: volume.emission names no grid; the loader picks temperature or flame
// by the names tools write (volume/vdb/grid_names.h) and sets Grid or Blackbody.
enum class EmissionMode { None, Grid, Blackbody, Auto };

// How the emission grid's value becomes k_e (docs/design.md, "Emission conventions").
enum class EmissionWeighting {
  None,        // k_e = emission (Cycles' Principled Volume, Arnold's default, ember's default)
  Absorption,  // k_e = sigma_a * emission, sigma_a = sigma_t (1 - albedo) (pbrt-v4's media, Arnold's option)
};

// How temperature grid values map to Kelvin.
enum class TemperatureMapping {
  ScaleThenOffset,  // kelvin = grid * scale + offset (a relative grid mapped to Kelvin)
  OffsetThenScale,  // kelvin = (grid - offset) * scale (pbrt-v4's temperatureoffset / temperaturescale)
};

// Which blackbody law maps a temperature to emission (volume/emission/blackbody.h).
enum class BlackbodyLaw {
  Ember,   // Planck's colour normalised so reference_kelvin emits luminance `scale` (ember's, openvdb convention)
  Cycles,  // Blender's Principled Volume: tint x sigma / pi x mix(1, T^4, intensity) x Cycles' Rec. 709 fit
  Pbrt,    // pbrt-v4's media: `scale` (Lescale) x its peak-normalised blackbody spectrum's RGB
};
// Whether the tool applies the law to the interpolated temperature (Cycles', pbrt's): the
// loader then refines the lattice before baking it (VolumeSpec::temperatureRefine).
inline bool lawAfterInterpolation(BlackbodyLaw l) { return l != BlackbodyLaw::Ember; }

struct EmissionSpec {
  EmissionMode mode = EmissionMode::None;
  std::string grid;                 // Grid: emission grid; Blackbody: temperature grid
  float scale = 1.0f;
  glm::vec3 color{1, 1, 1};         // Grid only
  float temperatureScale = 1.0f;    // Blackbody: kelvin from the grid by `temperatureMapping`
  float temperatureOffset = 0.0f;
  TemperatureMapping temperatureMapping = TemperatureMapping::ScaleThenOffset;
  float temperatureCutoff = 0.0f;   // Blackbody: voxels below this many Kelvin emit nothing (pbrt-v4: 100)
  EmissionWeighting weighting = EmissionWeighting::None;
  float referenceKelvin = 1500.0f;  // Blackbody, law Ember: this temperature emits luminance `scale` per unit length
  BlackbodyLaw law = BlackbodyLaw::Ember;
  float blackbodyIntensity = 1.0f;  // Blackbody, law Cycles: Blackbody Intensity (mix(1, T^4, this))
  glm::vec3 tint{1, 1, 1};          // Blackbody, law Cycles: Blackbody Tint
};

// Whose conventions a volume follows (docs/design.md, "Conventions"): where a
// voxel sits, which blackbody law, which defaults.
enum class VolumeConvention {
  OpenVdb,  // voxel i's centre at i x voxel size (OpenVDB's index-to-world); ember's laws
  Blender,  // Cycles 3.4: voxel i at (i + 0.5) x voxel size, the Principled Volume's keys and blackbody
  Pbrt,     // pbrt-v4's media: (grid - offset) x scale, 100 K cutoff, k_e = sigma_a Le
};
const char* conventionName(VolumeConvention c);

// Whether a medium of this albedo scatters: the one definition (the host's
// effect bits, the CLI's checks and `info` derive from it; shaders from the bits).
inline bool albedoScatters(const glm::vec3& albedo) { return albedo.x > 0.0f || albedo.y > 0.0f || albedo.z > 0.0f; }

// What a level-set grid (GridClass level set: signed distance, negative inside)
// named as a density or emission grid becomes.
enum class LevelSetMode {
  Refuse,  // an error naming the grid and volume.level_set (default: a distance is not a density)
  Fog,     // OpenVDB's sdfToFogVolume: 1 inside, 0 outside, a ramp over the inner narrow band
};

// volume.motion: velocity (Eulerian) blur from a velocity grid (volume/motion/velocity_cells.h).
struct VelocitySpec {
  std::string grid;                 // "": the file's vel / velocity / v (a vec3 grid or split components); "none": off
  float scale = 1.0f;               // velocity_scale: multiplies the grid's velocity
  float fps = 24.0f;                // frames per second (unit "second")
  bool perFrame = false;            // unit "frame": the grid holds world units per frame, not per second
  float maxSpeed = 0.0f;            // > 0: speeds above it (world units per unit, after scale) are clamped; 0: none
};

struct VolumeSpec {
  std::filesystem::path file;       // absolute (resolved against the scene file's folder)
  std::filesystem::path sceneFile;  // the scene that names it: loading errors start with it
  std::string densityGrid;          // "": picked from the file by name (volume/vdb/grid_names.h)
  float sigmaTScale = 1.0f;         // sigma_t = density * sigmaTScale, 1/world unit
  glm::vec3 albedo{0, 0, 0};
  float phaseG = 0.0f;              // Henyey-Greenstein asymmetry
  EmissionSpec emission;
  uint32_t filter = EMBER_FILTER_TRILINEAR;
  uint32_t storage = EMBER_STORAGE_FLOAT;
  LevelSetMode levelSet = LevelSetMode::Refuse;
  glm::mat4 worldFromVdbWorld{1.0f};  // optional scene transform after the VDB's own (keyed: at the shutter's open)
  std::vector<TransformKey> transformKeys;  // volume.transform as keys (scene/motion.h); empty: static
  VelocitySpec motion;              // volume.motion
  VolumeConvention convention = VolumeConvention::OpenVdb;
  // Where voxel i's value sits in its grid's index space: i + this on every axis
  // (0: OpenVDB's voxel centres; 0.5: Cycles 3.4's). Applied to every grid read.
  double voxelPlacement = 0.0;
  // A blackbody law applied after interpolation (Cycles'): ember bakes it per voxel,
  // so the lattice is refined this many times first (trilinear refinement is exact
  // for sigma_t and the temperature); 0: chosen from the estimated per-voxel mapping error.
  int temperatureRefine = 0;
  bool scatters() const { return albedoScatters(albedo); }
};

// integrator.max_depth -1: paths end only by escaping or by Russian roulette
// (as Mitsuba's -1); the renderer runs bounces until no path is alive.
constexpr uint32_t kUnboundedDepth = 0xFFFFFFFFu;
// A max depth as users write it: the number, or "unbounded".
inline std::string depthName(uint32_t depth) { return depth == kUnboundedDepth ? "unbounded" : std::to_string(depth); }

struct IntegratorSpec {
  // Defaults measured best on the explosion scenes (docs/performance.md).
  uint32_t estimator = EMBER_ESTIMATOR_COMBINED;
  uint32_t combinedWeight = EMBER_WEIGHT_RESIDUAL;
  uint32_t technique = EMBER_TECHNIQUE_PT;
  uint32_t maxDepth = 16;           // scattering events per path; kUnboundedDepth: no limit
  uint32_t rrDepth = 5;             // Russian roulette from this many scattering events on (docs/design.md)
  uint32_t spp = 64;
  uint32_t seed = 1;
  uint32_t sampler = EMBER_SAMPLER_SOBOL;  // integrator.sampler: sobol (QMC over the whole path) | independent
  uint32_t residualPoints = EMBER_RESIDUAL_POINTS_AUTO;  // integrator.residual_points
  uint32_t replicates = EMBER_REPLICATES;  // integrator.replicates: 1 or EMBER_REPLICATES (shared/path_sequence.h)
  bool exact = true;                // a non-scattering volume is integrated exactly (no random walk)
};

struct EnvironmentSpec {
  bool present = false;
  glm::vec3 radiance{0.0f};         // constant radiance from every direction (no file)
  std::filesystem::path file;       // lat-long map, absolute (resolved against the scene file's folder); empty: constant
  glm::vec3 scale{1.0f};            // multiplies the map
  glm::vec3 rotateDeg{0.0f};        // map frame -> world: x, then y, then z
};

struct Scene {
  std::filesystem::path path;       // the scene file
  CameraSpec camera;
  EnvironmentSpec environment;
  uint32_t width = 256, height = 256;
  bool pixelJitter = true;          // film.jitter: false renders through pixel centres (noise-free exact images)
  VolumeSpec volume;
  IntegratorSpec integrator;
};

Scene loadScene(const std::filesystem::path& path);

// Validation shared by the scene file and command-line overrides; `where` names the source.
void checkFilmSize(const std::string& where, int64_t width, int64_t height);
// Command-line --width / --height (-1: not given) over the scene's film, checked as the file's are.
void overrideFilmSize(Scene& scene, const std::string& where, int64_t width, int64_t height);
void checkSpp(const std::string& where, int64_t spp);
uint32_t parseEstimator(const std::string& where, const std::string& value);
uint32_t parseCombinedWeight(const std::string& where, const std::string& value);
uint32_t parseTechnique(const std::string& where, const std::string& value);
uint32_t parseSampler(const std::string& where, const std::string& value);
const char* samplerName(uint32_t sampler);
uint32_t parseResidualPoints(const std::string& where, const std::string& value);
const char* residualPointsName(uint32_t residualPoints);
uint32_t parseFilter(const std::string& where, const std::string& value);
uint32_t parseStorage(const std::string& where, const std::string& value);
const char* techniqueName(uint32_t technique);
const char* estimatorName(uint32_t estimator);
const char* combinedWeightName(uint32_t weight);
const char* filterName(uint32_t filter);
const char* storageName(uint32_t storage);

}  // namespace ember
