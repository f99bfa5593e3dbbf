// Adaptive sampling (`render --adaptive --target-error E`): samples go to the
// tiles of the film where they lower the image's error most per second, until
// the upper bound of the estimated error (analysis/replicate_error.h) is at or
// below E. docs/design.md "Adaptive sampling" has the reasoning; in short:
//
// 0. A uniform first check: minSpp samples of every pixel (what every tile
//    gets anyway). Met, done; a uniform render predicted to need fewer than
//    kPilotWorthSpp: no pilot can pay, the shape is even (step 3 on).
// 1. A pilot: kPilotSpp samples of every pixel from an independent sample
//    stream (another seed, kPilotSeedKey), then thrown away. Per tile it
//    measures the error e_t(n)^2 = v_t / n (its pixels' replicates, pooled over
//    the tile) and the cost of a sample c_t (steps).
// 2. The plan's shape: n_t(lambda) = lambda sqrt(v_t / c_t), the least time
//    sum_t P_t c_t n_t for the error sum_t P_t v_t / n_t (Lagrange), at least
//    minSpp, at most maxSpp, rounded up to the sample grid (m * 2^k, m in
//    8..15: even counts, both replicates equal). Each tile's v_t is raised to
//    half its 3x3 neighbourhood's mean (a tile whose pilot saw no rare path
//    would otherwise keep its floor count for ever). The pilot is charged to
//    it: where the shape and its pilot cost more than one count for every
//    tile (what a uniform render needs, by the same pilot), the shape is even
//    (AdaptiveResult::uniform says so).
// 3. Stages: the first renders firstStage of the lambda the pilot predicts to
//    meet E (the pilot overstates QMC's error at many samples), at most
//    kFirstStageSpp a pixel on average (it can overstate a film of mostly
//    zero samples 6x), samples
//    [0, n_t) of each tile's pixels, in rounds between the counts. Then the
//    image's bound: met, done; missed, the next lambda is the one the pilot's
//    prediction, scaled by what the film measured against it, says meets E
//    (at most twice the samples), and so on.
// 4. What depends on the samples: only lambda, one number for the whole film,
//    chosen by the image's estimate, as a uniform `--target-error` render
//    chooses its count. The shape comes from the independent pilot, so no tile
//    gets more or fewer samples for what its own samples showed (the bias of
//    a per-tile re-plan); tests/cli/adaptive_test.cpp measures the bias at the stop.
//
// Every pixel holds a prefix [0, n) of its sample stream, the one a uniform
// render gives it, so an adaptive film resumes, and a plan of equal counts is
// the uniform render bit for bit.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "analysis/replicate_error.h"
#include "io/film_state.h"
#include "render/renderer.h"

namespace ember {

// The pilot: samples [0, kPilotSpp) of another seed (the render's xor this),
// so its random numbers and pixel positions are independent of the render's.
inline constexpr uint32_t kPilotSeedKey = 0x9E3779B9u;
inline constexpr uint32_t kPilotSpp = 16;
// The first stage's most samples a pixel (mean over the film): 4 pilots.
inline constexpr uint32_t kFirstStageSpp = 4 * kPilotSpp;
// Below this uniform count (predicted by the first check) no plan earns its pilot back.
inline constexpr uint32_t kPilotWorthSpp = 4 * kPilotSpp;
// A path's fixed cost in steps (ray generation, the walk to the volume,
// accumulation), added to its measured steps to weigh a tile's sample cost.
inline constexpr double kPathOverheadSteps = 8.0;

// The smallest count of the sample grid (m * 2^k, m in 8..15) at or above n (n <= 2^31).
uint32_t roundUpToSampleGrid(uint64_t n);

// What the plan knows of one tile.
struct TileNoise {
  double pixels = 0;  // P_t
  double v = 0;       // e_t(n)^2 * n: its relative squared error at one sample
  double cost = 1;    // c_t: the time of one of its samples (any unit)
  uint32_t least = 0; // it holds this many already (or must get this many)
};

// The counts of the shape at scale lambda: clamp(lambda sqrt(v_t / c_t),
// least_t, most) rounded up to the sample grid (but never above `most`).
std::vector<uint32_t> countsAtScale(const std::vector<TileNoise>& tiles, double lambda, uint32_t most);

// The least lambda whose counts meet sum_t P_t v_t / n_t <= P target^2 (before
// the grid's rounding; the largest lambda of the search when even `most`
// everywhere misses it).
double scaleForTarget(const std::vector<TileNoise>& tiles, double target, uint32_t most);

// n_t for each tile: the least time sum_t P_t c_t n_t with sum_t P_t v_t / n_t
// <= P target^2, least_t <= n_t <= most, rounded up to the sample grid (but
// never above `most`). Where even `most` everywhere misses the target, every
// tile with v_t > 0 gets `most`.
std::vector<uint32_t> planTileSamples(const std::vector<TileNoise>& tiles, double target, uint32_t most);

// sqrt(sum_t P_t v_t / n_t / P): the relative error the tiles' noise predicts at counts n.
double predictedError(const std::vector<TileNoise>& tiles, const std::vector<uint32_t>& n);

struct AdaptiveOptions {
  double targetError = 0.01;
  uint32_t tileSize = 8;          // tiles of tileSize^2 pixels (smaller at the film's right and bottom edges)
  uint32_t minSpp = 16;            // every tile gets at least this many
  uint32_t maxSpp = 1u << 20;      // and at most this many (--spp)
  double planMargin = 1.06;        // the pilot's plan aims at targetError / planMargin (the bound lies ~4% above the estimate)
  double firstStage = 0.75;        // the first stage renders this share of the pilot's plan (its lambda)
  double replanMargin = 1.02;      // a later stage's, from the film's own estimate (many more samples)
  uint32_t maxRefinements = 32;    // stages after the first, in one run (each at least adds samples)
  double timeLimit = 0.0;          // seconds of this run, the pilot's included (checked between submits); 0: none
  double writeEvery = 10.0;        // seconds between checkpoints
  double targetSubmitSeconds = 0.25;
  const std::atomic<bool>* stop = nullptr;
};

struct AdaptiveProgress {
  uint64_t samplesDone = 0;        // pixel samples in the film
  uint64_t samplesPlanned = 0;     // pixel samples of the current plan
  uint64_t samplesAtStart = 0;     // pixel samples the film held when this run began
  double seconds = 0.0;            // of this run, pilot included
  double estimatedError = NAN;     // the upper bound, at the last plan reached
  uint32_t refinements = 0;
};

struct AdaptiveResult {
  bool met = false, stopped = false;
  double seconds = 0.0, pilotSeconds = 0.0;
  ErrorEstimate estimate;          // of the image, at the end
  double worstTileError = NAN;     // the largest tile's estimate
  double planSpeedup = 1.0;        // the first stage's: uniform time / (plan + pilot) time, by the pilot's estimates
  bool uniform = false;            // the shape could not beat one count for every tile: it is even
  bool pilotSkipped = false;       // the first check predicted fewer than kPilotWorthSpp uniformly: no pilot
  double firstCheckSpp = 0.0;      // what the uniform first check held (mean a pixel)
  uint32_t refinements = 0;        // stages after the first (each scales the same shape)
  uint32_t minSpp = 0, maxSpp = 0;
  double meanSpp = 0.0;
  uint64_t samples = 0;            // pixel samples in the film
  uint64_t samplesThisRun = 0;
};

// Renders adaptively into `renderer`'s film. `state`: the film's adaptive
// state from a resumed render (the film loaded), or empty (the film cleared
// or holding a uniform render of `uniformSpp` samples). `checkpoint` gets the
// state each `writeEvery` seconds and at the end (the film is the renderer's).
AdaptiveResult renderAdaptive(Renderer& renderer, const AdaptiveOptions& options, AdaptiveFilm& state, uint32_t uniformSpp,
                              const std::function<void(const AdaptiveProgress&)>& onProgress,
                              const std::function<void(const AdaptiveProgress&)>& onCheckpoint);

}  // namespace ember
