// ember render SCENE.json: progressive render to EXR (+ PNG preview, stats JSON): the
// command line, its scene overrides and frame sequences; each image is a RenderJob (cli/render_job.h).
#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/render_job.h"
#include "scene/frame_pattern.h"
#include "scene/scene.h"

namespace ember::cli {
namespace {

std::atomic<bool> gStop{false};
extern "C" void onSignal(int) { gStop.store(true); }

// The command line: the scene's overrides, the frames, and the job each frame runs.
struct RenderArgs {
  std::string scene, estimator, combinedWeight, technique, sampler, residualPoints, exact, frames;
  int64_t spp = -1, width = -1, height = -1, seed = -1, replicates = -1;  // -1: not given
  double targetError = NAN;  // NaN: not given (checked, then job.targetError)
  RenderJob job;
};

// The scene with the command line's overrides applied.
Scene prepareScene(const RenderArgs& a) {
  Scene scene = loadScene(a.scene);
  const std::string where = "command line";
  if (a.spp >= 0 && !a.job.samples.empty()) throw InputError("--spp and --samples: give one (--samples A:B renders samples A to B - 1)");
  if (a.spp >= 0) checkSpp(where + " --spp", a.spp), scene.integrator.spp = uint32_t(a.spp);
  if (!std::isnan(a.targetError)) {
    if (!(a.targetError > 0.0 && a.targetError < 1.0))
      throw InputError(fmt::format("--target-error {}: must lie in (0, 1) (a relative error: 0.01 is 1%)", a.targetError));
    if (!a.job.samples.empty())
      throw InputError("--target-error and --samples: a shard cannot stop on the error of the whole render; give one");
    if (a.spp < 0) scene.integrator.spp = 1u << 20;  // the error decides; this only caps it
  }
  if (a.job.tileSize < 4 || a.job.tileSize > 256)
    throw InputError(fmt::format("--adaptive-tile {}: must lie in [4, 256] pixels", a.job.tileSize));
  if (a.job.adaptive && std::isnan(a.targetError))
    throw InputError("--adaptive needs --target-error E: the estimated error the samples are spent to reach");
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
  if (!a.sampler.empty()) scene.integrator.sampler = parseSampler("--sampler", a.sampler);
  if (a.replicates >= 0) {
    if (a.replicates != 1 && a.replicates != int64_t(EMBER_REPLICATES))
      throw InputError(fmt::format("--replicates {}: must be 1 or {}", a.replicates, EMBER_REPLICATES));
    scene.integrator.replicates = uint32_t(a.replicates);
  }
  if (!a.residualPoints.empty()) scene.integrator.residualPoints = parseResidualPoints("--residual-points", a.residualPoints);
  if (!a.combinedWeight.empty()) scene.integrator.combinedWeight = parseCombinedWeight("--combined-weight", a.combinedWeight);
  if (a.seed >= 0) {
    if (a.seed > int64_t(0xFFFFFFFF)) throw InputError(fmt::format("--seed {}: must lie in [0, 2^32)", a.seed));
    scene.integrator.seed = uint32_t(a.seed);
  }
  if (a.targetError > 0.0 && scene.integrator.sampler == EMBER_SAMPLER_SOBOL && scene.integrator.replicates < 2)
    throw InputError(fmt::format("{}: integrator.replicates = 1 gives no error estimate, which --target-error stops on; "
                                 "use {} (the default)", scene.path.string(), EMBER_REPLICATES));
  if (a.job.time < 0 || !std::isfinite(a.job.time)) throw InputError("--time must be >= 0 seconds");
  if (a.job.writeEvery <= 0 || !std::isfinite(a.job.writeEvery)) throw InputError("--write-every must be > 0 seconds");
  return scene;
}

void run(const RenderArgs& a) {
  // From here on Ctrl-C / SIGTERM ask the render to stop and write what it has.
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  const Scene scene = prepareScene(a);
  RenderJob job = a.job;
  job.stop = &gStop;
  if (!std::isnan(a.targetError)) job.targetError = a.targetError;
  const std::string file = scene.volume.file.string();
  if (!hasFramePattern(file)) {
    if (!a.frames.empty())
      throw InputError(fmt::format("--frames {}: {}: volume.file {} has no frame pattern (a run of #, e.g. fire.####.vdb)",
                                   a.frames, scene.path.string(), file));
    if (runRenderJob(job, scene)) gExitCode = 130;
    return;
  }
  if (a.frames.empty())
    throw InputError(fmt::format("{}: volume.file {} is a frame sequence: give --frames FIRST-LAST (or one frame)",
                                 scene.path.string(), file));
  const auto [first, last] = parseFrameRange("--frames", a.frames);
  // Each frame writes its own image: OUT, the resumed image and the stats need a # run too.
  const std::string out = !job.out.empty()      ? job.out
                          : !job.resume.empty() ? job.resume
                                                : scene.path.stem().string() + ".####.exr";
  for (const std::string* p : {&out, &a.job.resume, &a.job.statsJson})
    if (!p->empty() && first != last && !hasFramePattern(*p))
      throw InputError(fmt::format("{}: renders frames {}-{}: it needs a frame pattern (a run of #, e.g. out.####.exr)", *p,
                                   first, last));
  for (int f = first; f <= last && !gStop.load(); ++f) {
    RenderJob frameJob = job;
    frameJob.out = substituteFrame(out, f);
    frameJob.resume = substituteFrame(job.resume, f);
    frameJob.statsJson = substituteFrame(job.statsJson, f);
    Scene frame = scene;
    frame.volume.file = substituteFrame(file, f);
    if (!job.quiet) std::cerr << fmt::format("ember: frame {} ({})\n", f, frame.volume.file.string());
    if (runRenderJob(frameJob, frame)) gExitCode = 130;
  }
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* c = app.add_subcommand("render", "Render a scene progressively to EXR");
  c->add_option("scene", a->scene, "Scene file (JSON)")->required();
  c->add_option("-o,--output", a->job.out, "Output EXR (default: <scene name>.exr)")->take_last();
  c->add_option("--spp", a->spp, "Samples per pixel (overrides integrator.spp)");
  c->add_option("--time", a->job.time, "Stop after this many seconds of rendering");
  c->add_option("--target-error", a->targetError,
                "Stop once the image's estimated relative error is at or below this (e.g. 0.01), checked at every power of "
                "two of samples; --spp (default 2^20) caps the samples");
  c->add_flag("--adaptive", a->job.adaptive,
              "With --target-error: after a pilot, spend samples on the tiles where they lower the error most per second "
              "(docs/design.md \"Adaptive sampling\")");
  c->add_option("--adaptive-tile", a->job.tileSize, "Adaptive sampling's tiles: N x N pixels (default 8; 4 to 256)");
  c->add_option("--estimator", a->estimator, "point | line | combined (stochastic; implies --exact off) | exact");
  c->add_option("--exact", a->exact, "on (default: integrate a non-scattering volume exactly) | off (stochastic estimator)");
  c->add_option("--combined-weight", a->combinedWeight, "majorant | local | residual");
  c->add_option("--kernel", a->job.kernel, "compacted (default: one pass per stage, over the live paths only) | wavefront (the same over every path) | megakernel (one fused pass)");
  c->add_option("--technique", a->technique, "pt | nee | nee-rr | fnee | fnee-connected (at scattering vertices)");
  c->add_option("--sampler", a->sampler,
                "sobol (default: every dimension of a path from a scrambled Sobol pair) | independent (plain Monte Carlo)");
  c->add_option("--replicates", a->replicates,
                "2 (default: sample i from replicate i mod 2, independent randomisations whose spread is the error "
                "estimate) | 1 (one sequence: no error estimate)");
  c->add_option("--residual-points", a->residualPoints,
                "auto (default) | everywhere | after_scattering | never: segments whose residual integral is estimated "
                "from a pair of points per brick instead of exactly over every lattice cell");
  c->add_option("--seed", a->seed, "Random seed");
  c->add_option("--width", a->width, "Film width");
  c->add_option("--height", a->height, "Film height");
  c->add_option("--write-every", a->job.writeEvery, "Seconds between intermediate writes (default 10)");
  c->add_option("--exposure", a->job.exposure, "Preview exposure in stops");
  c->add_option("--stats-json", a->job.statsJson, "Write figures (spp, seconds, samples/s, device) as JSON");
  c->add_option("--device", a->job.device, "Vulkan device index or name (default: lavapipe)");
  c->add_option("--cache", a->job.cache, "Brick cache: auto (default: for VDBs of 64 MiB or more) | on | off | verify (on, with every check in full)");
  c->add_option("--cache-dir", a->job.cacheDir, "Brick cache folder (default: $EMBER_CACHE_DIR, else ~/.cache/ember/bricks)");
  c->add_flag("--quiet", a->job.quiet, "No progress bar");
  c->add_flag("--progress-lines", a->job.progressLines,
              "Progress for a program that runs ember (the Blender add-on): a line \"progress DONE TARGET SECONDS\" "
              "on stdout after each submit (samples per pixel; the film's samples under --adaptive)");
  c->add_flag("--no-preview", a->job.noPreview, "Do not write OUT.png");
  c->add_flag("--error-channels", a->job.withError, "Also write the standard error of each pixel mean (stderr.R/G/B)");
  c->add_flag("--allow-old-driver", a->job.allowOldDriver, "Run on lavapipe older than Mesa 24 (wrong images)");
  c->add_option("--samples", a->job.samples,
                "A:B: render only the global sample indices [A, B) of every pixel (a shard; `ember merge` adds shards "
                "into the image one render makes)");
  c->add_option("--resume", a->job.resume, "Continue OUT.exr (from OUT.exr.film) up to --spp with the same settings; writes OUT.exr");
  c->add_option("--wave-paths", a->job.wavePaths,
                "Path slots a wave aims for (default 65536; fewer where the device's buffer limits say so). "
                "The image does not depend on it");
  c->add_option("--frames", a->frames,
                "FIRST-LAST or N: render these frames of a volume.file sequence (fire.####.vdb) to OUT.####.exr");
  c->add_flag("--profile", a->job.profile, "Time every compute pass on the device (timestamp queries) and print where the time went; "
                                       "--stats-json gets pass_seconds");
  c->add_flag("--general-kernel", a->job.generalKernel, "Pipelines for every effect instead of the scene's (for comparison)");
  c->callback([a] { run(*a); });
}

}  // namespace ember::cli

namespace ember::cli {
int gExitCode = 0;
}
