// ember render SCENE.json: progressive render to EXR (+ PNG preview, stats JSON).
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/peak_memory.h"
#include "io/exr.h"
#include "io/film_state.h"
#include "render/progressive.h"
#include "render/render_identity.h"
#include "render/renderer.h"
#include "scene/effects.h"
#include "scene/frame_pattern.h"
#include "scene/scene.h"
#include "volume/brick_grid.h"
#include "volume/vdb_loader.h"
#include "volume/volume_loading.h"

namespace ember::cli {
namespace {

std::atomic<bool> gStop{false};
extern "C" void onSignal(int) { gStop.store(true); }

struct RenderArgs {
  std::string scene, out, estimator, combinedWeight, technique, device, statsJson, kernel = "compacted", exact, resume, frames;
  std::string samples;  // --samples A:B
  std::string cache = "auto", cacheDir;
  int64_t spp = -1, width = -1, height = -1, seed = -1, wavePaths = -1;  // -1: not given
  double time = 0.0, writeEvery = 10.0, exposure = 0.0;
  bool quiet = false, noPreview = false, withError = false, allowOldDriver = false, generalKernel = false, profile = false;
};

std::string formatDuration(double s) {
  if (!std::isfinite(s)) return "?";
  if (s < 60) return fmt::format("{:.0f}s", s);
  if (s < 3600) return fmt::format("{:.0f}m{:02.0f}s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f}h{:02.0f}m", std::floor(s / 3600), std::fmod(s / 60, 60));
}

// --samples A:B: the global sample indices [A, B) of every pixel (a shard of a
// render split across processes or machines; `ember merge` adds shards).
SampleRange parseSampleRange(const std::string& text) {
  const size_t colon = text.find(':');
  auto number = [&](const std::string& t) -> int64_t {
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 10) return -1;
    return std::stoll(t);
  };
  const int64_t a = colon == std::string::npos ? -1 : number(text.substr(0, colon));
  const int64_t b = colon == std::string::npos ? -1 : number(text.substr(colon + 1));
  if (a < 0 || b < 0) throw InputError(fmt::format("--samples {}: must be A:B, two sample indices (e.g. 0:256)", text));
  if (!(a < b) || b > (int64_t(1) << 31))
    throw InputError(fmt::format("--samples {}: must have 0 <= A < B <= 2^31", text));
  return SampleRange{uint32_t(a), uint32_t(b)};
}

void checkOutputPath(const std::filesystem::path& out) {
  if (out.extension() != ".exr") throw InputError(out.string() + ": output must be an .exr file");
  std::filesystem::path dir = out.parent_path().empty() ? "." : out.parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw OutputError(out.string() + ": output folder does not exist");
  if (::access(dir.c_str(), W_OK) != 0) throw OutputError(out.string() + ": output folder is not writable");
  if (std::filesystem::is_directory(out, ec)) throw OutputError(out.string() + ": is a directory");
}

// The scene with the command line's overrides applied.
Scene prepareScene(const RenderArgs& a) {
  Scene scene = loadScene(a.scene);
  const std::string where = "command line";
  if (a.spp >= 0 && !a.samples.empty()) throw InputError("--spp and --samples: give one (--samples A:B renders samples A to B - 1)");
  if (a.spp >= 0) checkSpp(where + " --spp", a.spp), scene.integrator.spp = uint32_t(a.spp);
  overrideFilmSize(scene, where, a.width, a.height);
  if (!a.estimator.empty()) {
    scene.integrator.estimator = parseEstimator("--estimator", a.estimator);
    // An explicit stochastic estimator on the command line is what the user wants to see.
    scene.integrator.exact = scene.integrator.estimator == EMBER_ESTIMATOR_EXACT;
  }
  if (!a.exact.empty()) {
    if (a.exact != "on" && a.exact != "off") throw InputError(fmt::format("--exact {}: must be on or off", a.exact));
    scene.integrator.exact = a.exact == "on";
    if (!scene.integrator.exact && scene.integrator.estimator == EMBER_ESTIMATOR_EXACT)
      throw InputError("--exact off contradicts the estimator \"exact\"");
  }
  if (scene.integrator.estimator == EMBER_ESTIMATOR_EXACT && scene.volume.scatters())
    throw InputError("--estimator exact needs a volume that does not scatter (volume.albedo 0)");
  if (!a.technique.empty()) scene.integrator.technique = parseTechnique("--technique", a.technique);
  if (!a.combinedWeight.empty()) scene.integrator.combinedWeight = parseCombinedWeight("--combined-weight", a.combinedWeight);
  if (a.seed >= 0) {
    if (a.seed > int64_t(0xFFFFFFFF)) throw InputError(fmt::format("--seed {}: must lie in [0, 2^32)", a.seed));
    scene.integrator.seed = uint32_t(a.seed);
  }
  if (a.time < 0 || !std::isfinite(a.time)) throw InputError("--time must be >= 0 seconds");
  if (a.writeEvery <= 0 || !std::isfinite(a.writeEvery)) throw InputError("--write-every must be > 0 seconds");
  return scene;
}

// Prints the device time per pass (--profile: where a sample's time goes,
// docs/performance.md "Where the time goes"); returns it as {pass: seconds}.
nlohmann::json reportProfile(const vkx::PassProfiler& prof, double renderSeconds) {
  nlohmann::json passSeconds = nlohmann::json::object();
  const double total = prof.totalSeconds();
  std::cerr << fmt::format("ember: profile: {:.2f} s of device time in passes ({:.0f}% of the render's {:.2f} s)\n", total,
                           renderSeconds > 0 ? 100.0 * total / renderSeconds : 0.0, renderSeconds);
  for (const auto& e : prof.entries()) {
    std::cerr << fmt::format("ember: profile: {:<24} {:>7} dispatches {:>8.3f} s {:>5.1f}%\n", e.pass, e.dispatches, e.seconds,
                             total > 0 ? 100.0 * e.seconds / total : 0.0);
    passSeconds[e.pass] = e.seconds;
  }
  if (prof.missed()) std::cerr << fmt::format("ember: profile: {} dispatches not timed (too many in one submit)\n", prof.missed());
  return passSeconds;
}

// One image: `a`'s paths and `scene`'s volume file are this frame's.
void renderFrame(const RenderArgs& a, const Scene& frameScene) {
  Scene scene = frameScene;
  const std::vector<std::string> gridChoices = resolveGridNames(scene.volume);
  std::filesystem::path out = !a.out.empty()    ? std::filesystem::path(a.out)
                              : !a.resume.empty() ? std::filesystem::path(a.resume)
                                                  : std::filesystem::path(scene.path.stem().string() + ".exr");
  checkOutputPath(out);

  const bool tty = !a.quiet && ::isatty(STDERR_FILENO);
  auto warn = [](const std::string& m) { std::cerr << "ember: warning: " << m << "\n"; };
  const auto loadStart = std::chrono::steady_clock::now();
  VolumeLoadOptions lo;
  lo.cache = parseBrickCacheMode(a.cache, "--cache");
  lo.cacheDir = a.cacheDir;
  LoadedVolume loaded = loadVolume(scene.volume, lo, warn);
  BrickGrid& grid = loaded.grid;
  const VolumeField& field = loaded.field;
  const double loadSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - loadStart).count();
  const BrickGridStats& st = grid.stats;
  auto environment = loadEnvironment(scene.path, scene.environment, warn);
  // An empty grid (a simulation's first frames) was warned about and renders
  // black; a volume that has voxels but emits nothing is a scene mistake.
  const bool emits = std::max(st.maxValue[1], std::max(st.maxValue[2], st.maxValue[3])) > 0.0f;
  const std::string whyDark = emits ? "" : explainNoEmission(scene.volume, field);
  if (!field.empty() && !emits && !environment)
    throw InputError(scene.path.string() + ": the scene has no emission (volume.emission absent or zero) and no environment: it "
                     "renders black" + (whyDark.empty() ? "" : "; " + whyDark));
  if (!whyDark.empty()) warn(scene.path.string() + ": nothing emits: " + whyDark);

  vkx::ContextOptions co;
  co.device = a.device;
  co.allowOldDriver = a.allowOldDriver;
  vkx::Context ctx(co);
  RenderSettings rs = settingsFromScene(scene, environment);
  // Test hook: pages of at most N voxel blocks (a small volume over many pages; tests/cli/faults_test.cpp).
  if (const char* pages = std::getenv("EMBER_TEST_VOXEL_PAGE_BLOCKS")) rs.voxelPageBlocks = std::stoull(pages);
  if (!a.quiet) {
    std::cerr << fmt::format("ember: {} ({}), {}x{}, {} spp, estimator {}\n", ctx.deviceName(), ctx.driverInfo(),
                             scene.width, scene.height, scene.integrator.spp, estimatorName(rs.estimator));
    for (auto& c : gridChoices) std::cerr << "ember: " << c << "\n";
    for (auto& e : sceneEffects(scene, grid.stats, environment.get())) std::cerr << "ember: " << formatEffect(e) << "\n";
  }
  if (a.kernel != "wavefront" && a.kernel != "compacted" && a.kernel != "megakernel")
    throw InputError(fmt::format("--kernel {}: must be wavefront, compacted or megakernel", a.kernel));
  rs.megakernel = a.kernel == "megakernel";
  rs.compactPaths = a.kernel == "compacted";
  rs.specialise = !a.generalKernel;
  if (a.wavePaths >= 0) {
    if (a.wavePaths < 1 || a.wavePaths > int64_t(1) << 30)
      throw InputError(fmt::format("--wave-paths {}: must lie in [1, 2^30]", a.wavePaths));
    rs.wavePaths = uint32_t(a.wavePaths);
  }
  // Everything the samples depend on (render/render_identity.h): a resumed
  // render must match it, and the image's metadata is written from it.
  const RenderIdentity identity = renderIdentity(rs, scene.volume, scene.environment, grid);
  // The samples of this film: [0, spp), or a shard's [A, B) (--samples).
  const SampleRange range = a.samples.empty() ? SampleRange{0, scene.integrator.spp} : parseSampleRange(a.samples);
  uint32_t firstSample = range.first;  // where this run starts (a resumed film holds [range.first, firstSample))
  double earlierSeconds = 0.0;         // a resumed film's rendering time
  FilmState state;
  if (!a.resume.empty()) {
    state = readFilmState(filmStatePath(a.resume));
    RenderIdentity saved;
    try {
      saved = RenderIdentity::parse(state.settings);
    } catch (const InputError&) {
      saved = {};
    }
    if (!saved.find("film_format"))
      throw InputError(fmt::format("--resume {}: its film was written by an older ember (film format 1, this one writes {}); "
                                   "render it again",
                                   a.resume, kFilmFormatVersion));
    if (*saved.find("film_format") != *identity.find("film_format"))
      throw InputError(fmt::format("--resume {}: its film is in film format {}, this ember reads format {}; render it again",
                                   a.resume, *saved.find("film_format"), kFilmFormatVersion));
    const std::string differences = describeDifferences(saved, identity);
    if (!differences.empty())
      throw InputError(fmt::format("--resume {}: it is another render: {}", a.resume, differences));
    if (state.pixels.size() != size_t(rs.filmRect().width) * rs.filmRect().height)
      throw InputError(fmt::format("--resume {}: its film holds {} pixels, not the {}x{} of this render", a.resume,
                                   state.pixels.size(), rs.width, rs.height));
    // A film continues where its one range ends, inside the range asked for.
    if (state.ranges.size() != 1 || state.ranges[0].first != range.first)
      throw InputError(fmt::format("--resume {}: it holds samples {}, which is not the start of the range {} asked for{}",
                                   a.resume, describeRanges(state.ranges), describeRanges({range}),
                                   state.ranges.size() == 1 && state.ranges[0].first > 0
                                       ? fmt::format(" (a shard: resume it with --samples {}:B)", state.ranges[0].first)
                                       : ""));
    // The sums hold state.spp samples: a target below it would write a smaller
    // count over them (and a later resume would mix the two), so refuse it.
    const uint32_t heldEnd = state.ranges[0].end;
    if (range.end < heldEnd)
      throw InputError(fmt::format("--resume {}: it holds {} spp (samples {}), more than the samples {} asked for (--spp, "
                                   "--samples or integrator.spp); ask for up to {} or more",
                                   a.resume, state.spp, describeRanges(state.ranges), describeRanges({range}), heldEnd));
    if (range.end == heldEnd) {
      if (!a.quiet) std::cerr << fmt::format("ember: {} already holds samples {}; nothing to render\n", a.resume,
                                             describeRanges(state.ranges));
      return;  // its image and film state stay as they are
    }
    firstSample = heldEnd;
    earlierSeconds = state.seconds;
    if (!a.quiet) std::cerr << fmt::format("ember: resuming {} at sample {}\n", a.resume, firstSample);
  }

  checkRenderFitsMemory(ctx, rs, grid, scene.path.string());
  Renderer renderer(ctx, grid, rs);
  const double voxelMiB = double(grid.voxels.bytes()) / (1 << 20);
  const bool paged = grid.voxels.fileBacked() && ctx.canImportHostMemory();
  grid.voxels.release();  // the device's pages hold them now (on lavapipe: host memory too)
  if (a.profile) renderer.enableProfiling();
  if (firstSample > range.first) {
    renderer.loadFilm(state.pixels);
    state.pixels = {};  // the renderer holds the sums now
  }
  if (!a.quiet) {
    std::cerr << "ember: memory: " << describeMemory(renderer.plan()) << "\n";
    std::cerr << fmt::format("ember: voxel pool: {:.1f} MiB of {} storage in {} device buffer{} (read by device address{}); "
                             "volume loaded and bricked in {:.2f} s, peak memory so far {:.0f} MiB; brick cache: {}\n",
                             voxelMiB, storageName(grid.storage), renderer.voxelPageCount(),
                             renderer.voxelPageCount() == 1 ? "" : "s",
                             paged ? "; mapped from the brick cache in place, paged in and out by the OS" : "", loadSeconds, peakMemoryMiB(), loaded.cache);
  }

  ProgressiveOptions po;
  po.firstSample = firstSample;
  po.spp = range.end;
  po.timeLimit = a.time;
  po.writeEvery = a.writeEvery;
  po.stop = &gStop;

  uint32_t writtenSpp = firstSample - range.first;  // spp of the image and film state on disk (a resumed one's until the first write)
  auto write = [&](const Progress& p) {
    if (p.samplesDone == range.first) return;  // stopped before any sample: keep whatever OUT holds
    const SampleRange held{range.first, p.samplesDone};
    Image img = renderer.readImage();
    // The identity's fields, then what is not identity: progress and provenance.
    Attributes attr;
    for (auto& [name, val] : identity.fields) attr["ember:" + name] = val;
    attr["ember:spp"] = int(held.count());
    attr["ember:samples"] = describeRanges({held});
    attr["ember:seconds"] = float(earlierSeconds + p.seconds);
    attr["ember:scene"] = std::filesystem::absolute(scene.path).string();
    attr["ember:volume.file"] = scene.volume.file.string();
    attr["ember:device"] = ctx.deviceName();
    writeExr(out, img, attr, a.withError);
    FilmState saved;
    saved.width = rs.filmRect().width;
    saved.height = rs.filmRect().height;
    saved.spp = held.count();
    saved.ranges = {held};
    saved.seconds = earlierSeconds + p.seconds;
    saved.settings = identity.serialise();
    saved.pixels = renderer.film();
    writeFilmState(filmStatePath(out), saved);
    writtenSpp = held.count();
    if (!a.noPreview) writePreviewPng(std::filesystem::path(out.string() + ".png"), img, float(a.exposure));
  };
  auto progress = [&](const Progress& p) {
    if (!tty) return;
    double frac = double(p.samplesDone - range.first) / double(p.samplesTarget - range.first);
    if (a.time > 0) frac = std::max(frac, std::min(1.0, p.seconds / a.time));
    int bar = int(frac * 30);
    double eta = frac > 0 ? p.seconds * (1 - frac) / frac : NAN;
    std::cerr << fmt::format("\r[{:<30}] {}/{} spp  {:.3g} Msamples/s  ETA {}   ", std::string(size_t(bar), '#'),
                             p.samplesDone - range.first, p.samplesTarget - range.first, p.samplesPerSecond * 1e-6,
                             formatDuration(eta))
              << std::flush;
  };
  ProgressiveResult r;
  try {
    r = renderProgressive(renderer, po, progress, write);
  } catch (const vkx::DeviceLost& e) {
    if (tty) std::cerr << "\n";
    // Every write is atomic: what is on disk is a whole image of writtenSpp samples.
    throw std::runtime_error(writtenSpp > 0 ? fmt::format("{}; {} keeps the last image written, {} spp: continue it with "
                                                          "--resume {}", e.what(), out.string(), writtenSpp, out.string())
                                            : fmt::format("{}; no image was written", e.what()));
  }
  if (tty) std::cerr << "\n";
  FilmTotals t = renderer.totals();
  // Rates of this run only: a resumed film also holds the earlier run's samples and steps
  // (this run's steps are taken as its share of the samples).
  const double share = r.spp > range.first ? double(r.spp - std::min(r.spp, firstSample)) / double(r.spp - range.first) : 0.0;
  t.samples = uint64_t(double(t.samples) * share + 0.5);
  t.steps *= share;
  double sps = r.seconds > 0 ? double(t.samples) / r.seconds : 0.0;
  const bool summary = !a.quiet || !tty;
  if (summary)
    std::cerr << fmt::format("ember: {} spp in {:.2f}s ({:.3g} Msamples/s, {:.3g} Gsteps/s){}{} -> {}\n",
                             a.samples.empty() ? fmt::format("{}", r.spp) : fmt::format("samples {}", describeRanges({{range.first, r.spp}})),
                             r.seconds,
                             sps * 1e-6, r.seconds > 0 ? t.steps / r.seconds * 1e-9 : 0.0,
                             t.nonFinite ? fmt::format(", {} non-finite samples skipped", t.nonFinite) : "",
                             r.stopped ? " (interrupted)" : "", out.string());
  // Both are biases the image cannot show: say them even with --quiet.
  if (t.nonFinite && !summary) std::cerr << fmt::format("ember: warning: {} non-finite samples were skipped\n", t.nonFinite);
  if (t.cutWalks)
    std::cerr << fmt::format("ember: warning: {} tracking walks reached the step limit ({} tentative collisions) and were cut "
                             "short, biasing their samples (an extreme majorant? see docs/design.md)\n",
                             t.cutWalks, rs.maxSteps);
  const nlohmann::json passSeconds = renderer.profiler() ? reportProfile(*renderer.profiler(), r.seconds) : nlohmann::json();
  if (!a.statsJson.empty()) {
    nlohmann::json j = {{"spp", r.spp - range.first},
                        {"samples", {range.first, r.spp}},
                        {"seconds", r.seconds},
                        {"samples_per_second", sps},
                        {"steps_per_second", r.seconds > 0 ? t.steps / r.seconds : 0.0},
                        {"steps_per_sample", t.samples ? t.steps / double(t.samples) : 0.0},
                        {"non_finite_samples", t.nonFinite},
                        {"cut_walks", t.cutWalks},
                        {"largest_sample", t.largestSample},
                        {"width", rs.width},
                        {"height", rs.height},
                        {"estimator", estimatorName(rs.estimator)},
                        {"technique", techniqueName(rs.technique)},
                        {"kernel", a.kernel},
                        {"effects", renderer.effects()},
                        {"pipeline_seconds", renderer.pipelineSeconds()},
                        {"device", ctx.deviceName()},
                        {"driver", ctx.driverInfo()},
                        {"interrupted", r.stopped},
                        {"load_seconds", loadSeconds},
                        {"brick_cache", loaded.fromCache ? "used" : loaded.cache.substr(0, loaded.cache.find(' '))}};
    if (renderer.profiler()) j["pass_seconds"] = passSeconds;
    writeFileAtomically(a.statsJson, j.dump(2) + "\n");
  }
  if (r.stopped) gExitCode = 130;
}

void run(const RenderArgs& a) {
  // From here on Ctrl-C / SIGTERM ask the render to stop and write what it has.
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  const Scene scene = prepareScene(a);
  const std::string file = scene.volume.file.string();
  if (!hasFramePattern(file)) {
    if (!a.frames.empty())
      throw InputError(fmt::format("--frames {}: {}: volume.file {} has no frame pattern (a run of #, e.g. fire.####.vdb)",
                                   a.frames, scene.path.string(), file));
    renderFrame(a, scene);
    return;
  }
  if (a.frames.empty())
    throw InputError(fmt::format("{}: volume.file {} is a frame sequence: give --frames FIRST-LAST (or one frame)",
                                 scene.path.string(), file));
  const auto [first, last] = parseFrameRange("--frames", a.frames);
  // Each frame writes its own image: OUT, the resumed image and the stats need a # run too.
  const std::string out = !a.out.empty()      ? a.out
                          : !a.resume.empty() ? a.resume
                                              : scene.path.stem().string() + ".####.exr";
  for (const std::string* p : {&out, &a.resume, &a.statsJson})
    if (!p->empty() && first != last && !hasFramePattern(*p))
      throw InputError(fmt::format("{}: renders frames {}-{}: it needs a frame pattern (a run of #, e.g. out.####.exr)", *p,
                                   first, last));
  for (int f = first; f <= last && !gStop.load(); ++f) {
    RenderArgs fa = a;
    fa.out = substituteFrame(out, f);
    fa.resume = substituteFrame(a.resume, f);
    fa.statsJson = substituteFrame(a.statsJson, f);
    Scene frame = scene;
    frame.volume.file = substituteFrame(file, f);
    if (!a.quiet) std::cerr << fmt::format("ember: frame {} ({})\n", f, frame.volume.file.string());
    renderFrame(fa, frame);
  }
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* c = app.add_subcommand("render", "Render a scene progressively to EXR");
  c->add_option("scene", a->scene, "Scene file (JSON)")->required();
  c->add_option("-o,--output", a->out, "Output EXR (default: <scene name>.exr)")->take_last();
  c->add_option("--spp", a->spp, "Samples per pixel (overrides integrator.spp)");
  c->add_option("--time", a->time, "Stop after this many seconds of rendering");
  c->add_option("--estimator", a->estimator, "point | line | combined (stochastic; implies --exact off) | exact");
  c->add_option("--exact", a->exact, "on (default: integrate a non-scattering volume exactly) | off (stochastic estimator)");
  c->add_option("--combined-weight", a->combinedWeight, "majorant | local | residual");
  c->add_option("--kernel", a->kernel, "compacted (default: one pass per stage, over the live paths only) | wavefront (the same over every path) | megakernel (one fused pass)");
  c->add_option("--technique", a->technique, "pt | nee | nee-rr | fnee | fnee-connected (at scattering vertices)");
  c->add_option("--seed", a->seed, "Random seed");
  c->add_option("--width", a->width, "Film width");
  c->add_option("--height", a->height, "Film height");
  c->add_option("--write-every", a->writeEvery, "Seconds between intermediate writes (default 10)");
  c->add_option("--exposure", a->exposure, "Preview exposure in stops");
  c->add_option("--stats-json", a->statsJson, "Write figures (spp, seconds, samples/s, device) as JSON");
  c->add_option("--device", a->device, "Vulkan device index or name (default: lavapipe)");
  c->add_option("--cache", a->cache, "Brick cache: auto (default: for VDBs of 64 MiB or more) | on | off");
  c->add_option("--cache-dir", a->cacheDir, "Brick cache folder (default: $EMBER_CACHE_DIR, else ~/.cache/ember/bricks)");
  c->add_flag("--quiet", a->quiet, "No progress bar");
  c->add_flag("--no-preview", a->noPreview, "Do not write OUT.png");
  c->add_flag("--error-channels", a->withError, "Also write the standard error of each pixel mean (stderr.R/G/B)");
  c->add_flag("--allow-old-driver", a->allowOldDriver, "Run on lavapipe older than Mesa 24 (wrong images)");
  c->add_option("--samples", a->samples,
                "A:B: render only the global sample indices [A, B) of every pixel (a shard; `ember merge` adds shards "
                "into the image one render makes)");
  c->add_option("--resume", a->resume, "Continue OUT.exr (from OUT.exr.film) up to --spp with the same settings; writes OUT.exr");
  c->add_option("--wave-paths", a->wavePaths,
                "Path slots a wave aims for (default 65536; fewer where the device's buffer limits say so). "
                "The image does not depend on it");
  c->add_option("--frames", a->frames,
                "FIRST-LAST or N: render these frames of a volume.file sequence (fire.####.vdb) to OUT.####.exr");
  c->add_flag("--profile", a->profile, "Time every compute pass on the device (timestamp queries) and print where the time went; "
                                       "--stats-json gets pass_seconds");
  c->add_flag("--general-kernel", a->generalKernel, "Pipelines for every effect instead of the scene's (for comparison)");
  c->callback([a] { run(*a); });
}

}  // namespace ember::cli

namespace ember::cli {
int gExitCode = 0;
}
