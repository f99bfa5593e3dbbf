#include "render/progressive.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace ember {

// The smallest power of two above n (n < 2^31).
static uint64_t nextPowerOfTwo(uint32_t n) {
  uint64_t p = 1;
  while (p <= n) p <<= 1;
  return p;
}

ProgressiveResult renderProgressive(Renderer& renderer, const ProgressiveOptions& o,
                                    const std::function<void(const Progress&)>& onProgress,
                                    const std::function<void(const Progress&)>& onCheckpoint) {
  using clock = std::chrono::steady_clock;
  const double pixels = double(renderer.settings().width) * renderer.settings().height;
  // The film holds firstSample samples; a count below it would disagree with its sums.
  if (o.firstSample > o.spp) throw std::invalid_argument("renderProgressive: firstSample above the target spp");
  ProgressiveResult r;
  r.spp = o.firstSample;
  double renderSeconds = 0.0, lastCheckpoint = 0.0;
  uint32_t batch = 1;
  Progress p;
  p.samplesTarget = o.spp;
  while (r.spp < o.spp) {
    if (o.stop && o.stop->load()) {
      r.stopped = true;
      break;
    }
    if (o.timeLimit > 0.0 && renderSeconds >= o.timeLimit) break;
    uint32_t n = std::min(batch, o.spp - r.spp);
    // The next power of two of samples, where atDoubling looks.
    if (o.atDoubling) n = uint32_t(std::min<uint64_t>(n, nextPowerOfTwo(r.spp) - r.spp));
    auto t0 = clock::now();
    renderer.renderSamples(r.spp, n);
    double dt = std::chrono::duration<double>(clock::now() - t0).count();
    renderSeconds += dt;
    r.spp += n;
    // Size the next submit to the target time from the rate just measured.
    double perSample = dt / n;
    double want = o.targetSubmitSeconds / std::max(perSample, 1e-6);
    if (o.timeLimit > 0.0) want = std::min(want, std::max(1.0, (o.timeLimit - renderSeconds) / std::max(perSample, 1e-9)));
    // Small films hold many samples per wave: let a submit hold several waves.
    batch = uint32_t(std::clamp(want, 1.0, std::max(4096.0, 64.0 * renderer.samplesPerWave())));
    p.samplesDone = r.spp;
    p.seconds = renderSeconds;
    p.samplesPerSecond = renderSeconds > 0 ? pixels * (r.spp - o.firstSample) / renderSeconds : 0.0;
    if (onProgress) onProgress(p);
    if (o.atDoubling && (r.spp & (r.spp - 1)) == 0 && o.atDoubling(p)) {
      r.converged = true;
      break;
    }
    if (onCheckpoint && renderSeconds - lastCheckpoint >= o.writeEvery && r.spp < o.spp) {
      onCheckpoint(p);
      lastCheckpoint = renderSeconds;
    }
  }
  r.seconds = renderSeconds;
  p.samplesDone = r.spp;
  p.seconds = renderSeconds;
  p.samplesPerSecond = renderSeconds > 0 ? pixels * (r.spp - o.firstSample) / renderSeconds : 0.0;
  if (onCheckpoint) onCheckpoint(p);
  return r;
}

}  // namespace ember
