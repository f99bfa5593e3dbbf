// The frame loop: uploads the brick grid once, then renders waves of one
// sample per pixel through the compute passes, accumulating into the film.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>

#include "light/environment_light.h"
#include "render/image.h"
#include "render/wave_plan.h"
#include "scene/scene.h"
#include "volume/bricks/brick_grid.h"
#include "volume/motion/velocity_cells.h"
#include "vk/compute_passes.h"
#include "vk/context.h"
#include "render/voxel_pages.h"

namespace ember {

// A rectangle of the image, in pixels (x right, y down from the top-left corner).
struct FilmRect {
  uint32_t x = 0, y = 0, width = 0, height = 0;
};

struct RenderSettings {
  uint32_t width = 256, height = 256;  // the camera's image
  // The film: this rectangle of the image (width 0: all of it). Each pixel gets
  // the same samples as in a render of the whole image.
  FilmRect crop;
  CameraSpec camera;             // camera.shutter: the interval paths draw their time from
  std::vector<TransformKey> transformKeys;  // the volume's keys (scene/motion.h); moving ones turn motion on
  // Velocity blur's cells for this shutter (volume/motion/velocity_cells.h; LoadedVolume::velocity); null: none.
  // Cells that move turn EMBER_EFFECT_VELOCITY on.
  std::shared_ptr<const VelocityCells> velocity;
  uint32_t estimator = EMBER_ESTIMATOR_COMBINED;
  uint32_t combinedWeight = EMBER_WEIGHT_RESIDUAL;
  uint32_t filter = EMBER_FILTER_TRILINEAR;
  uint32_t seed = 1;
  uint32_t sampler = EMBER_SAMPLER_SOBOL;  // where a path's pairs come from (shared/path_sequence.h)
  uint32_t replicates = EMBER_REPLICATES;  // 1 or EMBER_REPLICATES: the sequence's independent randomisations
  uint32_t residualPoints = EMBER_RESIDUAL_POINTS_AUTO;  // EMBER_RESIDUAL_POINTS_*: integrator.residual_points
  glm::vec3 albedo{0.0f};        // > 0 in any channel: paths scatter
  float phaseG = 0.0f;
  uint32_t maxDepth = 16;        // scattering events per path; kUnboundedDepth: no limit
  uint32_t rrDepth = 5;          // Russian roulette from this depth on (IntegratorSpec::rrDepth)
  uint32_t technique = EMBER_TECHNIQUE_PT;
  bool megakernel = false;       // one fused pass per wave instead of the wavefront passes
  bool compactPaths = true;      // wavefront: after each segment, per-path passes run over the live paths only
                                 // (measured 1.07-1.13x faster, docs/performance.md)
  std::shared_ptr<const EnvironmentLight> environment;  // null: no environment light
  bool specialise = true;        // pipelines built for the scene's effects only (false: the general kernel)
  bool pixelJitter = true;       // primary rays jittered over the pixel (box filter); false: pixel centres
  // Path slots a wave aims for (fewer where the device's limits say so,
  // render/wave_plan.h): a film with fewer pixels renders several samples per
  // pixel in one wave, so small films keep the device as busy as large ones;
  // a larger film is rendered in several waves of pixel ranges.
  uint32_t wavePaths = 1u << 16;
  uint32_t filmChunkPixels = 0;  // > 0: film chunks hold at most this many pixels (tests; 0: as many as a buffer holds)
  uint64_t voxelPageBlocks = 0;  // > 0: voxel pages hold at most this many blocks (tests; 0: as many as an allocation holds)
  uint64_t tablePageEntries = 0; // > 0: header and emission alias pages hold at most this many entries (tests)
  // Tentative collisions per tracking walk before it is cut (counted, reported): a
  // safety net against runaway loops; only extreme majorant-to-density contrasts reach it (tests lower it).
  uint32_t maxSteps = 1u << 26;
  bool scatters() const { return albedoScatters(albedo); }
  bool moves() const { return transformMoves(transformKeys, camera.shutter.x, camera.shutter.y); }
  bool advects() const { return velocity && velocity->moves(); }
  // Even and odd sample indices are independent estimates (analysis/replicate_error.h).
  bool estimatesError() const { return sampler == EMBER_SAMPLER_INDEPENDENT || replicates > 1; }
  FilmRect filmRect() const { return crop.width > 0 ? crop : FilmRect{0, 0, width, height}; }
};

// The EMBER_EFFECT_* bits of a frame, decided once here from the settings and
// the loaded data: FrameConstants.effects (what shaders' has_*() read) and the
// pipelines' SPEC_EFFECTS when they are specialised.
uint32_t frameEffects(const RenderSettings& settings, const BrickGrid& grid);

// The render settings a scene asks for (film, camera, integrator, volume optics,
// environment); the caller may override fields after.
RenderSettings settingsFromScene(const Scene& scene, std::shared_ptr<const EnvironmentLight> environment);

// integrator.residual_points with "auto" resolved from the albedo (EMBER_RESIDUAL_POINTS_AUTO_ALBEDO).
uint32_t resolvedResidualPoints(const RenderSettings& settings);

// The limits a wave plan must respect on this device.
DeviceLimits deviceLimits(const vkx::Context& ctx);
// Bytes of scene data a render uploads: brick headers, voxels, emission and environment tables.
// A voxel pool mapped from a brick cache file and imported in place (voxelPagesInPlace
// for the pages RenderSettings::voxelPageBlocks gives) is not counted: the
// operating system pages it in and out (out of core).
// With velocity blur (`velocity` moving) its cells and emission table instead of the grid's emission table.
uint64_t sceneUploadBytes(const vkx::Context& ctx, const BrickGrid& grid, const EnvironmentLight* environment,
                          const VelocityCells* velocity = nullptr, uint64_t voxelPageBlocks = 0);

// Throws InputError starting with `where` when the render's memory (render/wave_plan.h)
// exceeds the device's heap; on a CPU device (lavapipe) host copies count too.
void checkRenderFitsMemory(const vkx::Context& ctx, const RenderSettings& settings, const BrickGrid& grid, const std::string& where);

struct FilmTotals {
  uint64_t samples = 0;        // path samples accumulated over all pixels
  double steps = 0;            // voxel + tracking steps over all samples
  uint32_t nonFinite = 0;      // samples skipped because they were NaN or infinite
  uint32_t cutWalks = 0;       // tracking walks stopped by max_steps (each biases its sample)
  uint32_t aboveMajorant = 0;  // velocity-blurred lookups above their cell's majorant (each biases its sample)
  float largestSample = 0.0f;  // largest |sample| in any channel: far above the mean says heavy tails
};

class Renderer {
 public:
  Renderer(const vkx::Context& ctx, const BrickGrid& grid, const RenderSettings& settings);

  // Renders samples [firstSample, firstSample + count) of every film pixel, one
  // submit per film chunk, in waves of the plan. The film is the same for any plan.
  void renderSamples(uint32_t firstSample, uint32_t count);
  // The same for the listed film pixels only (sorted, distinct; adaptive
  // sampling): each gets exactly the samples renderSamples would give it.
  void renderPixelSamples(const std::vector<uint32_t>& filmPixels, uint32_t firstSample, uint32_t count);
  void clearFilm();
  // Samples from here on use `seed` (FrameConstants::seed) instead of settings().seed:
  // adaptive sampling's pilot, an independent stream thrown away after its plan.
  void setSeed(uint32_t seed);
  // Replaces the running sums (a resumed render); `pixels` must match the film size.
  void loadFilm(const std::vector<gpu::FilmPixel>& pixels);
  // A copy of the running sums (double) per film pixel, row-major over the film rectangle.
  std::vector<gpu::FilmPixel> film() const;

  // Mean and standard error of the mean per pixel (the error needs >= 2 samples).
  Image readImage() const;
  FilmTotals totals() const;

  const RenderSettings& settings() const { return settings_; }
  const WavePlan& plan() const { return plan_; }
  // Device buffers the voxel pool is split into (render/voxel_pages.h).
  size_t voxelPageCount() const { return voxelPages_.pages.size(); }
  bool poolInPlace() const { return voxelPages_.inPlace; }  // the voxel pool's segments imported, not copied
  size_t headerPageCount() const { return brickTable_.headers.pages.size(); }
  size_t emissionPageCount() const { return brickTable_.emission.pages.size(); }
  uint32_t samplesPerWave() const { return plan_.samplesPerWave; }
  // EMBER_EFFECT_* bits of the pipelines in use.
  uint32_t effects() const { return spec_.effects; }
  double pipelineSeconds() const { return passes_->pipelineSeconds(); }
  // Device time per pass from now on (render --profile); null until enabled.
  void enableProfiling();
  const vkx::PassProfiler* profiler() const { return profiler_.get(); }

 private:
  // Deeper paths are rendered in submits of this many bounces, the live-path
  // count read between them (renderDeepWave); shallower ones in one submit a chunk.
  static constexpr uint32_t kBouncesPerSubmit = 64;
  // One wave: path slots `paths` over film pixels [firstPixel, firstPixel +
  // rangePixels) of film chunk `chunk`, samples from `firstSample` on.
  // With a pixel list, firstPixel indexes it (PushConstants::pixel_list).
  struct Wave {
    uint32_t firstSample, paths, firstPixel, rangePixels, chunk, filmBase;
    uint64_t pixelList = 0;
    gpu::PushConstants push(bool listed) const;
  };
  template <class F> void forEachFilmPixel(F&& f) const;
  // The waves over pixels [p0, p1) (of the film, or of the pixel list at
  // `pixelList`) inside film chunk `chunk`, for samples [firstSample, end), in render order.
  std::vector<Wave> rangeWaves(uint32_t chunk, uint32_t p0, uint32_t p1, uint64_t pixelList, uint32_t firstSample,
                               uint32_t end) const;
  // Renders `waves` of one film chunk: one submit, or wave by wave for deep paths.
  void renderWaves(const std::vector<Wave>& waves);
  // One submit, timed pass by pass when profiling.
  void submit(const std::function<void(vk::CommandBuffer)>& record);
  void renderWave(vk::CommandBuffer cb, Wave w);
  // Next events (when the technique has them) and the scatter of one bounce.
  void scatterStep(vk::CommandBuffer cb, Wave w, bool listed);
  // A wave of deep or unbounded paths: bounces in batches of kBouncesPerSubmit,
  // one submit each, until no path is alive (the live-path count read between).
  void renderDeepWave(Wave w);
  void runPass(vk::CommandBuffer cb, const char* pass, Wave w, bool listed);
  void compactPaths(vk::CommandBuffer cb, Wave w);
  void generateCameraRays(vk::CommandBuffer cb, Wave w);
  void trackSegments(vk::CommandBuffer cb, Wave w, bool listed);
  void integrateNextEvents(vk::CommandBuffer cb, Wave w, bool listed);
  void scatter(vk::CommandBuffer cb, Wave w, bool listed);
  void accumulateFilm(vk::CommandBuffer cb, Wave w);

  const vkx::Context& ctx_;
  RenderSettings settings_;
  vkx::SpecConstants spec_;
  WavePlan plan_;
  DeviceBrickTable brickTable_;  // headers, nodes and the emission alias table, in pages
  vkx::Buffer frame_, paths_, counters_, environmentTexels_, environmentAlias_, pathList_;
  vkx::Buffer pixelList_;      // addressed: renderPixelSamples' film pixels (grown on demand)
  vkx::Buffer velocityCells_;  // addressed (FrameConstants.velocity.cells); a placeholder without velocity blur
  VoxelPages voxelPages_;
  std::vector<vkx::Buffer> filmChunks_;  // film pixels [k * plan_.chunkPixels, ...) in chunk k
  std::unique_ptr<vkx::ComputePasses> passes_;
  std::unique_ptr<vkx::PassProfiler> profiler_;
};

}  // namespace ember
