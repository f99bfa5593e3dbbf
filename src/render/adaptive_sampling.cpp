#include "render/adaptive_sampling.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>

#include "analysis/image_error.h"
#include "analysis/replicate_error.h"
#include "render/film_sums.h"

namespace ember {

uint32_t roundUpToSampleGrid(uint64_t n) {
  if (n < 16) return uint32_t(std::max<uint64_t>(n, 1));
  int k = 0;
  while ((n >> (k + 4)) != 0) ++k;  // n in [8 * 2^k, 16 * 2^k): counts m * 2^k, m in 8..16, around it
  const uint64_t step = uint64_t(1) << k;
  return uint32_t(std::min<uint64_t>((n + step - 1) / step * step, uint64_t(1) << 31));
}

namespace {

double lowerCount(const TileNoise& t, uint32_t most) { return std::max<double>(1.0, std::min<double>(t.least, most)); }

double countAt(const TileNoise& t, double lambda, uint32_t most) {
  const double lo = lowerCount(t, most);
  if (!(t.v > 0)) return lo;
  return std::clamp(lambda * std::sqrt(t.v / std::max(t.cost, 1e-30)), lo, double(most));
}

}  // namespace

std::vector<uint32_t> countsAtScale(const std::vector<TileNoise>& tiles, double lambda, uint32_t most) {
  std::vector<uint32_t> n(tiles.size());
  for (size_t i = 0; i < tiles.size(); ++i) {
    const double c = std::ceil(countAt(tiles[i], lambda, most) - 1e-9);
    n[i] = std::min(most, std::max<uint32_t>(roundUpToSampleGrid(uint64_t(c)), std::min(tiles[i].least, most)));
  }
  return n;
}

double scaleForTarget(const std::vector<TileNoise>& tiles, double target, uint32_t most) {
  double pixels = 0;
  for (const TileNoise& t : tiles) pixels += t.pixels;
  const double budget = pixels * target * target;
  auto errorAt = [&](double lambda) {
    double e = 0;
    for (const TileNoise& t : tiles) e += t.pixels * t.v / countAt(t, lambda, most);
    return e;
  };
  // The error falls as lambda grows; the smallest lambda meeting the budget (by bisection in log lambda).
  double lo = 1e-30, hi = 1e30;
  if (errorAt(hi) > budget) return hi;
  for (int i = 0; i < 200; ++i) {
    const double mid = std::sqrt(lo * hi);
    (errorAt(mid) <= budget ? hi : lo) = mid;
  }
  return hi;
}

std::vector<uint32_t> planTileSamples(const std::vector<TileNoise>& tiles, double target, uint32_t most) {
  return countsAtScale(tiles, scaleForTarget(tiles, target, most), most);
}

double predictedError(const std::vector<TileNoise>& tiles, const std::vector<uint32_t>& n) {
  double e = 0, pixels = 0;
  for (size_t i = 0; i < tiles.size(); ++i) {
    pixels += tiles[i].pixels;
    if (tiles[i].v > 0) e += tiles[i].pixels * tiles[i].v / std::max<double>(n[i], 1.0);
  }
  return pixels > 0 ? std::sqrt(e / pixels) : 0.0;
}

namespace {

using clock = std::chrono::steady_clock;

// The film cut into tiles: tile t's film pixels, and each pixel's tile.
struct Tiles {
  uint32_t width = 0, height = 0, size = 0, across = 0, count = 0;
  std::vector<uint32_t> ofPixel;
  std::vector<double> pixels;  // per tile
  Tiles(uint32_t w, uint32_t h, uint32_t s) : width(w), height(h), size(s) {
    across = (w + s - 1) / s;
    count = across * ((h + s - 1) / s);
    ofPixel.resize(size_t(w) * h);
    pixels.assign(count, 0.0);
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        const uint32_t t = (y / s) * across + x / s;
        ofPixel[size_t(y) * w + x] = t;
        pixels[t] += 1.0;
      }
  }
  // Film pixels of the tiles `in` says, in film order.
  std::vector<uint32_t> pixelList(const std::vector<char>& in) const {
    std::vector<uint32_t> list;
    for (uint32_t p = 0; p < ofPixel.size(); ++p)
      if (in[ofPixel[p]]) list.push_back(p);
    return list;
  }
};

// Per tile, its estimated squared relative error (e_t^2) at the count it
// holds, from its pixels' replicates pooled over the tile
// (analysis/replicate_error.h), and its cost per sample; the image's estimate
// pools every pixel.
struct TileEstimate {
  std::vector<double> error2, cost;
  std::vector<uint32_t> held;
  ErrorEstimate image;
  double worstTile = 0.0;
};

TileEstimate estimateTiles(const Tiles& tiles, const std::vector<gpu::FilmPixel>& film) {
  TileEstimate e;
  e.error2.assign(tiles.count, 0.0);
  e.cost.assign(tiles.count, 0.0);
  e.held.assign(tiles.count, 0);
  std::vector<double> steps(tiles.count, 0.0), samples(tiles.count, 0.0);
  for (uint32_t p = 0; p < film.size(); ++p) e.held[tiles.ofPixel[p]] = uint32_t(film[p].samples);
  const std::vector<double> denominators = errorDenominators(film, tiles.width);
  ErrorTerms image;
  for (uint32_t p = 0; p < film.size(); ++p) {
    const uint32_t t = tiles.ofPixel[p];
    const gpu::FilmPixel& px = film[p];
    steps[t] += px.steps;
    samples[t] += px.samples;
    const double d = image.addPixel(px, denominators[p]);
    if (!std::isnan(d)) e.error2[t] += d;
  }
  for (uint32_t t = 0; t < tiles.count; ++t) {
    e.error2[t] /= tiles.pixels[t];
    e.cost[t] = (samples[t] > 0 ? steps[t] / samples[t] : 0.0) + kPathOverheadSteps;
    e.worstTile = std::max(e.worstTile, std::sqrt(e.error2[t]));
  }
  e.image = image.pooled();
  return e;
}

std::vector<TileNoise> noiseOf(const Tiles& tiles, const TileEstimate& e, const std::vector<uint32_t>& least) {
  std::vector<TileNoise> noise(tiles.count);
  for (uint32_t t = 0; t < tiles.count; ++t) noise[t] = TileNoise{tiles.pixels[t], e.error2[t] * e.held[t], e.cost[t], least[t]};
  return noise;
}

// The pilot's noise, each tile's raised to kNeighbourFloor of its 3x3
// neighbourhood's mean. A 16-spp pilot misses rare paths: a tile at a
// silhouette whose pilot saw none reads v = 0 and would keep its floor count
// however far the stages scale (measured: one such 4x4 tile held half the
// image's error after 8 stages). The neighbours' noise is the pilot's own, so
// the shape still depends on no sample of the image.
constexpr double kNeighbourFloor = 0.5;
std::vector<TileNoise> flooredByNeighbours(const Tiles& tiles, std::vector<TileNoise> noise) {
  const uint32_t across = tiles.across, down = tiles.count / tiles.across;
  std::vector<double> floor(tiles.count, 0.0);
  for (uint32_t ty = 0; ty < down; ++ty)
    for (uint32_t tx = 0; tx < across; ++tx) {
      double sum = 0, pixels = 0;
      for (uint32_t y = ty ? ty - 1 : 0; y <= std::min(ty + 1, down - 1); ++y)
        for (uint32_t x = tx ? tx - 1 : 0; x <= std::min(tx + 1, across - 1); ++x) {
          const TileNoise& n = noise[y * across + x];
          sum += n.pixels * n.v, pixels += n.pixels;
        }
      floor[ty * across + tx] = kNeighbourFloor * sum / pixels;
    }
  for (uint32_t t = 0; t < tiles.count; ++t) noise[t].v = std::max(noise[t].v, floor[t]);
  return noise;
}

}  // namespace

AdaptiveResult renderAdaptive(Renderer& renderer, const AdaptiveOptions& o, AdaptiveFilm& state, uint32_t uniformSpp,
                              const std::function<void(const AdaptiveProgress&)>& onProgress,
                              const std::function<void(const AdaptiveProgress&)>& onCheckpoint) {
  const FilmRect rect = renderer.settings().filmRect();
  if (!state.empty() && state.tileSize != o.tileSize)
    throw std::logic_error("renderAdaptive: the film's tiles are of another size");
  const Tiles tiles(rect.width, rect.height, o.tileSize);
  const auto start = clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  AdaptiveResult r;
  AdaptiveProgress progress;
  const double pixelsTotal = double(rect.width) * rect.height;
  auto count = [&](const std::vector<uint32_t>& perTile) {
    uint64_t s = 0;
    for (uint32_t t = 0; t < tiles.count; ++t) s += uint64_t(tiles.pixels[t]) * perTile[t];
    return s;
  };
  // The counts at scale lambda, or at the largest scale whose counts hold at most `samples` pixel samples.
  // Where QMC gains (the last estimate's error well under the samples' own
  // spread), an even shape's counts are powers of two, as a uniform render's
  // checks are: between them a (0,2)-sequence's error is no better than at
  // the one below.
  bool nets = false;
  auto counts = [&](const std::vector<TileNoise>& noise, double lambda) {
    std::vector<uint32_t> n = countsAtScale(noise, lambda, o.maxSpp);
    if (r.uniform && nets)
      for (size_t t = 0; t < n.size(); ++t) n[t] = std::max(n[t], std::min(o.maxSpp, uint32_t(std::bit_ceil(uint64_t(n[t])))));
    return n;
  };
  // The counts at scale lambda, or at the largest scale whose counts hold at most `samples` pixel samples.
  auto within = [&](const std::vector<TileNoise>& noise, double lambda, uint64_t samples) {
    std::vector<uint32_t> n = counts(noise, lambda);
    if (count(n) <= samples) return n;
    double lo = 0.0, hi = lambda;
    for (int i = 0; i < 100; ++i) {
      const double mid = 0.5 * (lo + hi);
      (count(counts(noise, mid)) > samples ? hi : lo) = mid;
    }
    return counts(noise, lo);
  };
  std::vector<uint32_t> held = estimateTiles(tiles, renderer.film()).held;
  const uint64_t samplesAtStart = count(held);  // what the film held when this run began (the first check is this run's)
  std::vector<uint32_t> least(tiles.count);
  for (uint32_t t = 0; t < tiles.count; ++t) least[t] = std::max(std::max(o.minSpp, 1u), held[t]);

  // Samples [first, first + count) of every pixel with `seed`, in submits of
  // about targetSubmitSeconds (the first of one sample a pixel), so a stop
  // request is heard on large films and a small film's is not a string of
  // nearly empty submits. False when stopped.
  auto renderEvery = [&](uint32_t seed, uint32_t first, uint32_t count) {
    const uint32_t own = renderer.settings().seed;
    double perSample = 0.0;
    for (uint32_t k = 0; k < count;) {
      if (o.stop && o.stop->load()) return false;
      const uint32_t n = perSample > 0 ? uint32_t(std::clamp(o.targetSubmitSeconds / perSample, 1.0, double(count - k))) : 1u;
      const auto t0 = clock::now();
      renderer.setSeed(seed);
      renderer.renderSamples(first + k, n);
      renderer.setSeed(own);
      perSample = std::chrono::duration<double>(clock::now() - t0).count() / n;
      k += n;
    }
    return true;
  };
  // The shape every stage scales, kept in the film's state (resumes scale the same one).
  auto keepShape = [&](const std::vector<TileNoise>& noise) {
    state.planNoise.resize(tiles.count);
    state.planCost.resize(tiles.count);
    for (uint32_t t = 0; t < tiles.count; ++t) state.planNoise[t] = float(noise[t].v), state.planCost[t] = float(noise[t].cost);
  };
  bool done = false;  // the uniform first check met the target
  if (state.empty()) {
    state.tileSize = o.tileSize;
    state.refinements = 0;
    // First what every tile gets anyway, uniformly: minSpp samples of every
    // pixel (a resumed uniform film already holds them). Its estimate decides,
    // as a uniform render's first check would: met, the render is that; short
    // of kPilotWorthSpp, no plan can earn its pilot back and the shape is even.
    const uint32_t floorSpp = std::max(o.minSpp, 1u);
    if (uniformSpp < floorSpp) {
      if (uniformSpp > 0) renderer.clearFilm();  // fewer than the floor: start over (one stream, no gaps)
      if (!renderEvery(renderer.settings().seed, 0, std::min(floorSpp, o.maxSpp))) {
        renderer.clearFilm();
        state = AdaptiveFilm{};
        r.stopped = true;
        return r;
      }
      held = estimateTiles(tiles, renderer.film()).held;
      for (uint32_t t = 0; t < tiles.count; ++t) least[t] = std::max(least[t], held[t]);
    }
    const TileEstimate firstCheck = estimateTiles(tiles, renderer.film());
    const ErrorEstimate& fe = firstCheck.image;
    nets = fe.valid() && fe.error < 0.7 * fe.independent;
    const double uniformNeed = fe.valid() && fe.upper > 0 ? count(held) / pixelsTotal * std::pow(fe.upper / o.targetError, 2.0) : 0.0;
    r.firstCheckSpp = count(held) / pixelsTotal;
    std::vector<TileNoise> noise;
    if (fe.valid() && fe.upper <= o.targetError) {
      done = true;
      noise = noiseOf(tiles, firstCheck, least);
    } else if (uniformNeed < kPilotWorthSpp) {
      noise = noiseOf(tiles, firstCheck, least);
      r.pilotSkipped = true;
    } else {
      // The pilot, from samples no render uses; thrown away after the plan
      // (the film of the first check is put back).
      const std::vector<gpu::FilmPixel> kept = renderer.film();
      renderer.clearFilm();
      if (!renderEvery(renderer.settings().seed ^ kPilotSeedKey, 0, kPilotSpp)) {
        renderer.loadFilm(kept);
        state = AdaptiveFilm{};
        r.stopped = true;
        return r;
      }
      const TileEstimate pilot = estimateTiles(tiles, renderer.film());
      renderer.loadFilm(kept);
      noise = flooredByNeighbours(tiles, noiseOf(tiles, pilot, std::vector<uint32_t>(tiles.count, kPilotSpp)));
      for (uint32_t t = 0; t < tiles.count; ++t) noise[t].least = least[t];
      r.pilotSeconds = elapsed();
    }
    const double target = o.targetError / o.planMargin;
    // One count for every tile: the shape of a uniform render.
    std::vector<TileNoise> even = noise;
    double v = 0, c = 0;
    for (const TileNoise& t : noise) v += t.pixels * t.v, c += t.pixels * t.cost;
    for (TileNoise& t : even) t.v = v / pixelsTotal, t.cost = c / pixelsTotal;
    if (done || r.pilotSkipped) {
      // No pilot: the shape is even (the film's tiles must not shape their own counts).
      noise = even;
      r.uniform = true;
    } else {
      // The pilot is charged to the shape: where its plan and the pilot take
      // longer than one count for every tile (the same pilot's estimate of
      // what a uniform render needs), the shape is even.
      const std::vector<uint32_t> planned = planTileSamples(noise, target, o.maxSpp);
      const std::vector<uint32_t> uniform = planTileSamples(even, target, o.maxSpp);
      double planCost = 0, uniformCost = 0, pilotCost = 0;
      for (uint32_t t = 0; t < tiles.count; ++t) {
        planCost += noise[t].pixels * noise[t].cost * planned[t];
        uniformCost += noise[t].pixels * noise[t].cost * uniform[t];
        pilotCost += noise[t].pixels * noise[t].cost * kPilotSpp;
      }
      r.planSpeedup = planCost + pilotCost > 0 ? uniformCost / (planCost + pilotCost) : 1.0;
      if (r.planSpeedup < 1.0) {
        noise = even;
        r.uniform = true;
      }
    }
    // The first stage takes a share of what the estimate predicts: the pilot
    // overstates the error of QMC at many samples (its error falls faster
    // than 1 / n) and of the floored tiles, so the film's own estimate, at the
    // share, says where the last stage lies. It holds at most kFirstStageSpp
    // samples a pixel (mean): a 16-spp estimate of a film of mostly zero
    // samples (the point estimator) can overstate its error 6x, and the
    // stages after it double at most.
    state.planned = done ? held : within(noise, o.firstStage * scaleForTarget(noise, target, o.maxSpp),
                                         std::max<uint64_t>(count(held), uint64_t(kFirstStageSpp * pixelsTotal)));
    keepShape(noise);
  } else if (state.planNoise.empty()) {
    // A film from before the shape was kept: the shape from its own tiles.
    const TileEstimate now = estimateTiles(tiles, renderer.film());
    const std::vector<TileNoise> noise = noiseOf(tiles, now, least);
    keepShape(noise);
  }
  if (state.planned.size() != tiles.count || state.planNoise.size() != tiles.count || state.planCost.size() != tiles.count)
    throw std::logic_error("renderAdaptive: the film's adaptive state is of another film");
  r.uniform = r.uniform || std::all_of(state.planNoise.begin(), state.planNoise.end(), [&](float x) { return x == state.planNoise.front(); });
  // The shape every stage scales, bounded below by what each tile holds.
  auto shape = [&] {
    std::vector<TileNoise> noise(tiles.count);
    for (uint32_t t = 0; t < tiles.count; ++t)
      noise[t] = TileNoise{tiles.pixels[t], double(state.planNoise[t]), double(state.planCost[t]), std::max(least[t], held[t])};
    return noise;
  };

  // A resumed plan stays under this run's cap (--spp may have been lowered).
  for (uint32_t t = 0; t < tiles.count; ++t) state.planned[t] = std::min(state.planned[t], std::max(held[t], o.maxSpp));
  double lastCheckpoint = 0.0;
  auto report = [&] {
    progress.samplesDone = count(held);
    progress.samplesPlanned = count(state.planned);
    progress.seconds = elapsed();
    progress.refinements = state.refinements;
    progress.samplesAtStart = samplesAtStart;
    if (onProgress) onProgress(progress);
  };

  auto checkpoint = [&] {
    if (onCheckpoint && elapsed() - lastCheckpoint >= o.writeEvery) {
      onCheckpoint(progress);
      lastCheckpoint = elapsed();
    }
  };

  // Renders the plan: rounds between consecutive counts where a tile ends.
  // False when stopped or out of time.
  auto renderPlan = [&]() -> bool {
    std::set<uint32_t> cuts;
    for (uint32_t t = 0; t < tiles.count; ++t) {
      cuts.insert(held[t]);
      cuts.insert(state.planned[t]);
    }
    double perPixelSample = 0.0;  // seconds, measured
    for (auto it = cuts.begin(); it != cuts.end() && std::next(it) != cuts.end(); ++it) {
      const uint32_t b = *std::next(it);
      std::vector<char> in(tiles.count, 0);
      for (uint32_t t = 0; t < tiles.count; ++t) in[t] = held[t] <= *it && state.planned[t] >= b;
      const std::vector<uint32_t> list = tiles.pixelList(in);
      uint32_t a = *it;
      while (a < b && !list.empty()) {
        if (o.stop && o.stop->load()) return false;
        if (o.timeLimit > 0.0 && elapsed() >= o.timeLimit) return false;
        const double want = perPixelSample > 0 ? o.targetSubmitSeconds / (perPixelSample * double(list.size())) : 1.0;
        const uint32_t n = uint32_t(std::clamp(want, 1.0, double(b - a)));
        const auto t0 = clock::now();
        renderer.renderPixelSamples(list, a, n);
        const double dt = std::chrono::duration<double>(clock::now() - t0).count();
        perPixelSample = dt / (double(n) * double(list.size()));
        a += n;
        for (uint32_t t = 0; t < tiles.count; ++t)
          if (in[t]) held[t] = a;
        report();
        if (a < b) checkpoint();
      }
      checkpoint();  // between rounds
    }
    return true;
  };

  const uint32_t refinementsBefore = state.refinements;
  for (;;) {
    const bool whole = renderPlan();
    const TileEstimate e = estimateTiles(tiles, renderer.film());
    nets = e.image.valid() && e.image.error < 0.7 * e.image.independent;
    progress.estimatedError = e.image.upper;
    r.estimate = e.image;
    r.worstTileError = e.worstTile;
    if (!whole) {
      r.stopped = !(o.timeLimit > 0.0 && elapsed() >= o.timeLimit);
      break;
    }
    if (e.image.valid() && e.image.upper <= o.targetError) {
      r.met = true;
      break;
    }
    // Missed: the next stage scales the same shape. The pilot's prediction at
    // the counts held, scaled by what the film measured against it (its
    // bound, so that the bound meets the target), says where.
    bool room = false;
    for (uint32_t t = 0; t < tiles.count; ++t) room = room || held[t] < o.maxSpp;
    if (state.refinements - refinementsBefore >= o.maxRefinements || !room || !e.image.valid()) break;
    const std::vector<TileNoise> noise = shape();
    const double predicted = predictedError(noise, held);
    const double measured = e.image.upper > 0 ? e.image.upper : e.image.error;
    const double aim = predicted > 0 && measured > 0 ? o.targetError / o.replanMargin * predicted / measured : o.targetError;
    std::vector<uint32_t> next;
    // At most twice the samples a stage: one estimate moves the plan no further.
    const uint64_t have = count(held);
    next = within(noise, scaleForTarget(noise, aim, o.maxSpp), 2 * have);
    if (next == held) break;  // nothing more to render: the target is out of reach under the cap
    state.planned = std::move(next);
    ++state.refinements;
  }
  report();
  if (onCheckpoint) onCheckpoint(progress);

  r.seconds = elapsed();
  r.refinements = state.refinements;
  r.samples = count(held);
  r.samplesThisRun = r.samples - samplesAtStart;
  r.minSpp = *std::min_element(held.begin(), held.end());
  r.maxSpp = *std::max_element(held.begin(), held.end());
  r.meanSpp = double(r.samples) / pixelsTotal;
  return r;
}

}  // namespace ember
