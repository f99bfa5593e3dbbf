#include "render/renderer.h"

#include <algorithm>
#include <cstddef>
#include <cstring>

#include <fmt/format.h>

#include "render/camera.h"
#include "render/film_sums.h"
#include "shared/brick_layout.h"

namespace ember {

RenderSettings settingsFromScene(const Scene& scene, std::shared_ptr<const EnvironmentLight> environment) {
  RenderSettings rs;
  rs.width = scene.width;
  rs.height = scene.height;
  rs.camera = scene.camera;
  rs.transformKeys = scene.volume.transformKeys;
  rs.pixelJitter = scene.pixelJitter;
  rs.estimator = scene.integrator.estimator;
  rs.combinedWeight = scene.integrator.combinedWeight;
  rs.filter = scene.volume.filter;
  rs.seed = scene.integrator.seed;
  rs.sampler = scene.integrator.sampler;
  rs.replicates = scene.integrator.replicates;
  rs.residualPoints = scene.integrator.residualPoints;
  rs.albedo = scene.volume.albedo;
  rs.phaseG = scene.volume.phaseG;
  rs.maxDepth = scene.integrator.maxDepth;
  rs.rrDepth = scene.integrator.rrDepth;
  rs.technique = scene.integrator.technique;
  rs.environment = std::move(environment);
  if (scene.integrator.exact && !rs.scatters()) rs.estimator = EMBER_ESTIMATOR_EXACT;
  return rs;
}

uint32_t resolvedResidualPoints(const RenderSettings& s) {
  if (s.residualPoints != EMBER_RESIDUAL_POINTS_AUTO) return s.residualPoints;
  // Measured (docs/performance.md, "Residual integrals from point pairs"): sampling the camera segment
  // too is 1.1-1.7x more efficient at albedo 0.4 and 0.8, and 0.29x without scattering.
  float a = std::max(s.albedo.x, std::max(s.albedo.y, s.albedo.z));
  return a >= float(EMBER_RESIDUAL_POINTS_AUTO_ALBEDO) ? EMBER_RESIDUAL_POINTS_EVERYWHERE : EMBER_RESIDUAL_POINTS_AFTER_SCATTERING;
}

DeviceLimits deviceLimits(const vkx::Context& ctx) {
  DeviceLimits l;
  l.maxBufferBytes = ctx.maxStorageBufferBytes();
  l.maxDispatchInvocations = ctx.maxDispatchInvocations();
  l.heapBytes = ctx.heapBytes();
  return l;
}

uint64_t sceneUploadBytes(const vkx::Context& ctx, const BrickGrid& grid, const EnvironmentLight* environment,
                          const VelocityCells* velocity, uint64_t voxelPageBlocks) {
  const bool paged =
      grid.voxels.fileBacked() && voxelPagesInPlace(ctx, grid.storage, voxelPageShift(ctx, grid.storage, voxelPageBlocks));
  const bool advects = velocity && velocity->moves();  // its cells and emission table replace the grid's
  uint64_t b = grid.table.bytes() + (paged ? 0 : grid.voxels.bytes()) +
               (advects ? velocity->bytes() : grid.emission.size() * sizeof(gpu::AliasSlot)) + sizeof(gpu::FrameConstants);
  if (environment && environment->isMap())
    b += environment->texels.size() * sizeof(gpu::EnvironmentTexel) + environment->alias.size() * sizeof(gpu::AliasSlot);
  return b;
}

void checkRenderFitsMemory(const vkx::Context& ctx, const RenderSettings& s, const BrickGrid& grid, const std::string& where) {
  const DeviceLimits limits = deviceLimits(ctx);
  const WavePlan plan = planWaves(s, limits, sceneUploadBytes(ctx, grid, s.environment.get(), s.velocity.get(), s.voxelPageBlocks));
  const bool cpu = ctx.properties().deviceType == vk::PhysicalDeviceType::eCpu;
  const uint64_t need = cpu ? plan.totalBytes() : plan.deviceBytes();
  if (limits.heapBytes == 0 || need <= limits.heapBytes) return;
  const FilmRect f = s.filmRect();
  throw InputError(fmt::format("{}: a {}x{} film needs {:.2f} GiB{}, more than the {:.2f} GiB memory of {} ({})", where, f.width,
                               f.height, double(need) / double(1ull << 30), cpu ? " of RAM" : " of device memory",
                               double(limits.heapBytes) / double(1ull << 30), ctx.deviceName(), describeMemory(plan)));
}

// The keys as shaders interpolate them (lib/motion.glsl), and the grid's local
// index space seen from the volume's frame before its rigid motion: the grid
// was built with the transform at the shutter's open, T0 R0 S, so
// index_from_object = index_from_world * T0 R0 (S stays in the grid's transform).
static gpu::MotionInfo motionInfo(const RenderSettings& s, const BrickGrid& grid) {
  gpu::MotionInfo m{};
  m.shutter = s.camera.shutter;
  m.key_count = uint32_t(s.transformKeys.size());
  for (size_t i = 0; i < s.transformKeys.size(); ++i) {
    const TransformKey& k = s.transformKeys[i];
    m.keys[i].translate = k.translate;
    m.keys[i].time = k.time;
    m.keys[i].rotate = glm::radians(k.rotateDeg);
  }
  TransformKey open = transformAt(s.transformKeys, s.camera.shutter.x);
  open.scale = glm::vec3(1.0f);
  const glm::dmat4 indexFromObject = glm::dmat4(grid.info.index_from_world) * glm::dmat4(transformMatrix(open));
  m.index_from_object = glm::mat4(indexFromObject);
  m.object_from_index = glm::mat4(glm::inverse(indexFromObject));
  return m;
}

uint32_t frameEffects(const RenderSettings& s, const BrickGrid& grid) {
  uint32_t e = 0u;
  if (s.scatters()) e |= EMBER_EFFECT_SCATTERING;
  if (!grid.emission.empty()) e |= EMBER_EFFECT_EMISSION;
  if (s.environment) e |= EMBER_EFFECT_ENVIRONMENT;
  if (s.environment && s.environment->isMap()) e |= EMBER_EFFECT_ENVIRONMENT_MAP;
  if (!grid.emission.empty() && grid.hasVacuumEmission(s.filter)) e |= EMBER_EFFECT_VACUUM_EMISSION;
  if (s.moves()) e |= EMBER_EFFECT_MOTION;
  if (s.advects()) e |= EMBER_EFFECT_VELOCITY;
  return e;
}

Renderer::Renderer(const vkx::Context& ctx, const BrickGrid& grid, const RenderSettings& settings)
    : ctx_(ctx), settings_(settings) {
  if (settings.estimator == EMBER_ESTIMATOR_EXACT && settings.scatters())
    throw std::logic_error("the exact integrator cannot render a scattering volume");
  const FilmRect film = settings.filmRect();
  if (film.width == 0 || film.height == 0 || uint64_t(film.x) + film.width > settings.width ||
      uint64_t(film.y) + film.height > settings.height)
    throw std::logic_error("Renderer: the film rectangle lies outside the image");
  plan_ = planWaves(settings, deviceLimits(ctx), sceneUploadBytes(ctx, grid, settings.environment.get(), settings.velocity.get(),
                                                                 settings.voxelPageBlocks));
  // Velocity blur samples emission over the cells' table instead of the grid's.
  const std::vector<gpu::AliasSlot>& emissionSlots = settings.advects() ? settings.velocity->emission : grid.emission;
  brickTable_ = uploadBrickTable(ctx, grid.table, emissionSlots, settings.tablePageEntries);
  uint32_t effects = frameEffects(settings, grid);
  if (brickTable_.paged()) effects |= EMBER_EFFECT_PAGED_TABLES;
  spec_.filter = settings.filter;
  spec_.storage = grid.storage;
  spec_.estimator = settings.estimator;
  spec_.combinedWeight = settings.combinedWeight;
  spec_.technique = settings.technique;
  // Specialised: only the effects the frame has, the rest compiled away (shaders/lib/resources.glsl has_*).
  spec_.effects = settings.specialise ? effects : EMBER_EFFECTS_ALL;

  gpu::FrameConstants fc{};
  fc.camera = makeCameraParams(settings.camera, settings.width, settings.height);
  fc.grid = grid.info;
  fc.film_size = glm::uvec2(settings.width, settings.height);
  fc.film_origin = glm::uvec2(film.x, film.y);
  fc.film_extent = glm::uvec2(film.width, film.height);
  fc.seed = settings.seed;
  fc.path_sampler = settings.sampler;
  fc.replicates = settings.replicates;
  fc.residual_points = resolvedResidualPoints(settings);
  fc.max_steps = settings.maxSteps;
  fc.albedo = settings.albedo;
  fc.phase_g = settings.phaseG;
  fc.max_depth = settings.maxDepth;
  fc.rr_depth = settings.rrDepth;
  fc.emission_brick_count = uint32_t(grid.emission.size());
  fc.brick_world_volume = grid.brickWorldVolume;
  if (settings.environment) fc.environment = settings.environment->gpuInfo();
  fc.emission_max = std::max(grid.stats.maxValue[1], std::max(grid.stats.maxValue[2], grid.stats.maxValue[3]));
  fc.pixel_jitter = settings.pixelJitter ? 1u : 0u;
  fc.effects = effects;
  fc.voxel_page_shift = voxelPageShift(ctx, grid.storage, settings.voxelPageBlocks);
  if (effects & EMBER_EFFECT_MOTION) fc.motion = motionInfo(settings, grid);
  fc.motion.shutter = settings.camera.shutter;  // paths draw their time from it with motion or velocity blur
  // Velocity blur: rays are clipped to the cells' box (the table grown by the
  // motion radius), and emission sampling runs over the cells' p_V.
  const bool advects = (effects & EMBER_EFFECT_VELOCITY) != 0u;
  if (advects) {
    const VelocityCells& v = *settings.velocity;
    if (v.dims != grid.table.dims + glm::uvec3(2 * v.marginBricks))
      throw std::logic_error("Renderer: velocity cells of another brick grid");
    fc.grid.bounds_min = v.boundsMin();
    fc.grid.bounds_max = v.boundsMax();
    fc.emission_brick_count = uint32_t(emissionSlots.size());
    velocityCells_ = ctx.createAddressedBuffer(v.cells.size() * sizeof(gpu::VelocityCell), "velocityCells");
    std::memcpy(velocityCells_.mapped, v.cells.data(), v.cells.size() * sizeof(gpu::VelocityCell));
    fc.velocity.cells = velocityCells_.address;
    fc.velocity.cell_min = v.cellMin;
    fc.velocity.cell_dims = v.dims;
  }

  frame_ = ctx.createStorageBuffer(sizeof(fc), "frameConstants");
  std::memcpy(frame_.mapped, &fc, sizeof(fc));
  voxelPages_ = uploadVoxelPages(ctx, grid, fc.voxel_page_shift);
  // The megakernel keeps paths in registers: one-slot placeholders.
  paths_ = ctx.createStorageBuffer(std::max<uint64_t>(plan_.pathBytes, sizeof(gpu::PathState)), "paths");
  pathList_ = ctx.createStorageBuffer(std::max<uint64_t>(plan_.pathListBytes, sizeof(gpu::PathListHeader) + 4), "pathList");
  for (uint32_t k = 0; k < plan_.chunks; ++k) {
    const uint32_t pixels = std::min(plan_.chunkPixels, plan_.filmPixels - k * plan_.chunkPixels);
    filmChunks_.push_back(ctx.createStorageBuffer(uint64_t(pixels) * sizeof(gpu::FilmPixel), "film"));
  }
  counters_ = ctx.createStorageBuffer(64, "counters");

  // A constant or absent environment binds one-entry tables (never read).
  const EnvironmentLight* env = settings.environment && settings.environment->isMap() ? settings.environment.get() : nullptr;
  environmentTexels_ = ctx.createStorageBuffer(env ? env->texels.size() * sizeof(gpu::EnvironmentTexel) : sizeof(gpu::EnvironmentTexel),
                                               "environmentTexels");
  environmentAlias_ = ctx.createStorageBuffer(env ? env->alias.size() * sizeof(gpu::AliasSlot) : sizeof(gpu::AliasSlot),
                                              "environmentAlias");
  if (env) {
    std::memcpy(environmentTexels_.mapped, env->texels.data(), env->texels.size() * sizeof(gpu::EnvironmentTexel));
    std::memcpy(environmentAlias_.mapped, env->alias.data(), env->alias.size() * sizeof(gpu::AliasSlot));
  }

  std::array<const vkx::Buffer*, EMBER_BINDING_COUNT> b{};
  b[EMBER_BINDING_FRAME] = &frame_;
  b[EMBER_BINDING_BRICK_HEADERS] = &brickTable_.address;
  b[EMBER_BINDING_BRICK_VOXELS] = &voxelPages_.table;
  b[EMBER_BINDING_RAYS] = &paths_;
  b[EMBER_BINDING_FILM] = &filmChunks_[0];
  b[EMBER_BINDING_COUNTERS] = &counters_;
  b[EMBER_BINDING_EMISSION] = &brickTable_.emission.table;
  b[EMBER_BINDING_ENVIRONMENT_TEXELS] = &environmentTexels_;
  b[EMBER_BINDING_ENVIRONMENT_ALIAS] = &environmentAlias_;
  b[EMBER_BINDING_PATH_LIST] = &pathList_;
  std::vector<const vkx::Buffer*> chunks;
  for (auto& c : filmChunks_) chunks.push_back(&c);
  passes_ = std::make_unique<vkx::ComputePasses>(ctx, b, chunks);
}

gpu::PushConstants Renderer::Wave::push(bool listed) const {
  gpu::PushConstants p{};
  p.sample_index = firstSample;
  p.path_count = paths;
  p.compacted = listed ? 1u : 0u;
  p.first_pixel = firstPixel;
  p.range_pixels = rangePixels;
  p.film_base = filmBase;
  p.pixel_list = pixelList;
  return p;
}

// One pass over every path of the wave, or with `listed` over the live paths
// that compactPaths listed, then a barrier before the next.
void Renderer::runPass(vk::CommandBuffer cb, const char* pass, Wave w, bool listed) {
  if (listed) passes_->dispatchIndirect(cb, pass, spec_, w.push(true), pathList_, 0, w.chunk);
  else passes_->dispatch(cb, pass, spec_, w.push(false), w.paths, w.chunk);
  vkx::ComputePasses::shaderBarrier(cb);
}

// Lists the live paths; the per-path passes after it run over the list.
void Renderer::compactPaths(vk::CommandBuffer cb, Wave w) {
  vkx::ComputePasses::shaderToTransferBarrier(cb);
  cb.fillBuffer(*pathList_.buffer, offsetof(gpu::PathListHeader, count), 4, 0u);
  vkx::ComputePasses::transferBarrier(cb);
  passes_->dispatch(cb, "compact_paths", spec_, w.push(false), w.paths, w.chunk);
  vkx::ComputePasses::shaderBarrier(cb);
  passes_->dispatch(cb, "size_path_list", spec_, w.push(false), 1, w.chunk);
  vkx::ComputePasses::indirectBarrier(cb);
}

void Renderer::generateCameraRays(vk::CommandBuffer cb, Wave w) { runPass(cb, "generate_camera_rays", w, false); }
void Renderer::trackSegments(vk::CommandBuffer cb, Wave w, bool listed) { runPass(cb, "track_segments", w, listed); }
void Renderer::integrateNextEvents(vk::CommandBuffer cb, Wave w, bool listed) {
  runPass(cb, "integrate_next_events", w, listed);
}
void Renderer::scatter(vk::CommandBuffer cb, Wave w, bool listed) { runPass(cb, "scatter", w, listed); }
void Renderer::accumulateFilm(vk::CommandBuffer cb, Wave w) {
  // One invocation per film pixel of the wave, each adding its samples of the wave in order.
  passes_->dispatch(cb, "accumulate_film", spec_, w.push(false), w.rangePixels, w.chunk);
  vkx::ComputePasses::shaderBarrier(cb);
}

// The pass order of one wave; a reader finds the algorithm here. A scene
// without scattering runs one segment per path and no scatter pass.
void Renderer::renderWave(vk::CommandBuffer cb, Wave w) {
  if (settings_.megakernel) {
    runPass(cb, "render_paths", w, false);  // the same stages fused, path state in registers
    return;
  }
  const uint32_t bounces = settings_.scatters() ? settings_.maxDepth : 0;
  generateCameraRays(cb, w);
  bool listed = false;  // the per-path passes run over the live-path list once it exists
  for (uint32_t depth = 0; depth <= bounces; ++depth) {
    trackSegments(cb, w, listed);
    if (depth == bounces) break;
    if (settings_.compactPaths) {
      compactPaths(cb, w);  // most paths end here (escape); RR ends a few in scatter
      listed = true;
    }
    scatterStep(cb, w, listed);
  }
  accumulateFilm(cb, w);
}

void Renderer::scatterStep(vk::CommandBuffer cb, Wave w, bool listed) {
  if (settings_.technique != EMBER_TECHNIQUE_PT && settings_.technique != EMBER_TECHNIQUE_FNEE_CONNECTED)
    integrateNextEvents(cb, w, listed);
  scatter(cb, w, listed);
}

// The same passes as renderWave, cut into submits of kBouncesPerSubmit bounces.
// Each submit ends with a compaction whose count the host reads: none alive,
// and the wave is accumulated without recording the bounces that would do nothing.
void Renderer::renderDeepWave(Wave w) {
  const uint32_t bounces = settings_.maxDepth;  // kUnboundedDepth: until every path has ended
  uint32_t depth = 0;
  bool done = false;
  for (bool first = true; !done; first = false) {
    submit([&](vk::CommandBuffer cb) {
      if (first) {
        generateCameraRays(cb, w);
      } else {
        scatterStep(cb, w, true);  // the last batch stopped after listing depth's live paths
        ++depth;
      }
      for (uint32_t k = 0;; ++k) {
        trackSegments(cb, w, !first || k > 0);
        if (depth == bounces) {
          accumulateFilm(cb, w);
          done = true;
          break;
        }
        compactPaths(cb, w);
        if (k + 1 == kBouncesPerSubmit) break;
        scatterStep(cb, w, true);
        ++depth;
      }
      vkx::ComputePasses::hostBarrier(cb);
    });
    if (!done && pathList_.as<gpu::PathListHeader>()->count == 0) {
      submit([&](vk::CommandBuffer cb) {
        accumulateFilm(cb, w);
        vkx::ComputePasses::hostBarrier(cb);
      });
      done = true;
    }
  }
}

void Renderer::enableProfiling() {
  profiler_ = std::make_unique<vkx::PassProfiler>(ctx_);
  passes_->setProfiler(profiler_.get());
}

void Renderer::submit(const std::function<void(vk::CommandBuffer)>& record) {
  ctx_.submitAndWait([&](vk::CommandBuffer cb) {
    if (profiler_) profiler_->begin(cb);
    record(cb);
  });
  if (profiler_) profiler_->collect();
}

std::vector<Renderer::Wave> Renderer::rangeWaves(uint32_t chunk, uint32_t p0, uint32_t p1, uint64_t pixelList,
                                                 uint32_t firstSample, uint32_t end) const {
  // Pixel ranges of the plan, each with as many samples a wave as its slots hold.
  const uint32_t c0 = chunk * plan_.chunkPixels;
  std::vector<Wave> waves;
  for (uint32_t r = p0; r < p1; r += plan_.rangePixels) {
    const uint32_t n = std::min(plan_.rangePixels, p1 - r);
    const uint32_t perWave = settings_.megakernel ? 1u : std::max(1u, plan_.pathSlots / n);
    for (uint32_t s = firstSample; s < end; s += perWave)
      waves.push_back(Wave{s, std::min(perWave, end - s) * n, r, n, chunk, c0, pixelList});
  }
  return waves;
}

void Renderer::renderWaves(const std::vector<Wave>& waves) {
  // Paths deeper than one submit's bounces go wave by wave in batches (renderDeepWave).
  const bool deep = !settings_.megakernel && settings_.scatters() && settings_.maxDepth > kBouncesPerSubmit;
  if (deep) {
    for (const Wave& w : waves) renderDeepWave(w);
    return;
  }
  submit([&](vk::CommandBuffer cb) {
    for (const Wave& w : waves) renderWave(cb, w);
    vkx::ComputePasses::hostBarrier(cb);
  });
}

void Renderer::renderSamples(uint32_t firstSample, uint32_t count) {
  // One submit per film chunk bounds a submit's length on large films.
  for (uint32_t chunk = 0; chunk < plan_.chunks; ++chunk) {
    const uint32_t c0 = chunk * plan_.chunkPixels, c1 = std::min(plan_.filmPixels, c0 + plan_.chunkPixels);
    renderWaves(rangeWaves(chunk, c0, c1, 0, firstSample, firstSample + count));
  }
}

void Renderer::renderPixelSamples(const std::vector<uint32_t>& filmPixels, uint32_t firstSample, uint32_t count) {
  if (filmPixels.empty() || count == 0) return;
  for (size_t i = 0; i < filmPixels.size(); ++i)
    if (filmPixels[i] >= plan_.filmPixels || (i > 0 && filmPixels[i] <= filmPixels[i - 1]))
      throw std::logic_error("renderPixelSamples: pixels must be sorted, distinct film pixels");
  const uint64_t bytes = filmPixels.size() * sizeof(uint32_t);
  if (pixelList_.size < bytes)
    pixelList_ = ctx_.createAddressedBuffer(std::max<uint64_t>(bytes, 1u << 16), "pixelList");
  std::memcpy(pixelList_.mapped, filmPixels.data(), bytes);
  // The list's pixels of each chunk are a run of it (sorted): waves over that run.
  size_t k = 0;
  for (uint32_t chunk = 0; chunk < plan_.chunks && k < filmPixels.size(); ++chunk) {
    const uint32_t c1 = std::min(plan_.filmPixels, (chunk + 1) * plan_.chunkPixels);
    size_t e = k;
    while (e < filmPixels.size() && filmPixels[e] < c1) ++e;
    if (e > k) renderWaves(rangeWaves(chunk, uint32_t(k), uint32_t(e), pixelList_.address, firstSample, firstSample + count));
    k = e;
  }
}

template <class F>
void Renderer::forEachFilmPixel(F&& f) const {
  uint32_t i = 0;
  for (const auto& chunk : filmChunks_) {
    const gpu::FilmPixel* p = chunk.as<gpu::FilmPixel>();
    const uint32_t n = std::min(plan_.chunkPixels, plan_.filmPixels - i);
    for (uint32_t k = 0; k < n; ++k, ++i) f(i, p[k]);
  }
}

void Renderer::setSeed(uint32_t seed) {
  frame_.as<gpu::FrameConstants>()->seed = seed;  // host-coherent; no submit is in flight between calls
}

void Renderer::clearFilm() {
  for (auto& c : filmChunks_) std::memset(c.mapped, 0, c.size);
  std::memset(counters_.mapped, 0, counters_.size);
}

void Renderer::loadFilm(const std::vector<gpu::FilmPixel>& pixels) {
  if (pixels.size() != plan_.filmPixels) throw std::logic_error("loadFilm: size mismatch");
  for (uint32_t k = 0; k < plan_.chunks; ++k) {
    const size_t first = size_t(k) * plan_.chunkPixels, n = std::min<size_t>(plan_.chunkPixels, pixels.size() - first);
    std::memcpy(filmChunks_[k].mapped, pixels.data() + first, n * sizeof(gpu::FilmPixel));
  }
}

std::vector<gpu::FilmPixel> Renderer::film() const {
  std::vector<gpu::FilmPixel> out(plan_.filmPixels);
  forEachFilmPixel([&](uint32_t i, const gpu::FilmPixel& p) { out[i] = p; });
  return out;
}

Image Renderer::readImage() const {
  const FilmRect rect = settings_.filmRect();
  Image img;
  img.width = rect.width;
  img.height = rect.height;
  img.rgb.resize(plan_.filmPixels);
  img.stdError.resize(plan_.filmPixels);
  forEachFilmPixel([&](uint32_t i, const gpu::FilmPixel& f) {
    filmPixelToImage(f, img.rgb[i], img.stdError[i]);
  });
  return img;
}

FilmTotals Renderer::totals() const {
  FilmTotals t;
  forEachFilmPixel([&](uint32_t, const gpu::FilmPixel& f) {
    t.samples += uint64_t(f.samples);
    t.steps += f.steps;
  });
  const uint32_t* c = counters_.as<uint32_t>();
  t.nonFinite = c[EMBER_COUNTER_NON_FINITE];
  t.cutWalks = c[EMBER_COUNTER_CUT_SEGMENTS];
  t.aboveMajorant = c[EMBER_COUNTER_ABOVE_MAJORANT];
  std::memcpy(&t.largestSample, &c[EMBER_COUNTER_MAX_SAMPLE], sizeof(float));
  return t;
}

}  // namespace ember
