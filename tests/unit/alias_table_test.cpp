// The emission sampling distribution over bricks (sampling/alias_table.h)
// on 1M bricks of log-normal power, with the shaders' own sampling code
// (shared/sampling.h, shared/rng.h): every brick can be drawn, and the realised
// frequencies follow the probabilities the estimators divide by (chi-square).
// Negative control: the previous float CDF searched with a 24-bit uniform,
// whose realised probabilities differ from the nominal p_V it divided by.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "shared/rng.h"
#include "shared/sampling.h"
#include "support/chi_square.h"
#include "sampling/alias_table.h"

using namespace ember;

namespace {

constexpr size_t kBricks = 1u << 20;
constexpr uint32_t kDraws = 1u << 25;

std::vector<AliasEntry> logNormalBricks() {
  std::mt19937_64 rng(5);
  std::lognormal_distribution<double> power(0.0, 3.0);
  std::vector<AliasEntry> e(kBricks);
  for (size_t i = 0; i < kBricks; ++i) e[i] = {uint32_t(3 * i + 1), power(rng)};  // sparse brick indices
  return e;
}

// Counts per entry of kDraws draws of the shaders' sampler.
std::vector<double> drawAlias(const std::vector<gpu::AliasSlot>& slots, const std::vector<AliasEntry>& entries) {
  std::vector<double> counts(entries.size(), 0.0);
  const uint32_t n = uint32_t(slots.size());
  for (uint32_t i = 0; i < kDraws; ++i) {
    gpu::Rng r = gpu::rng_make(i, 0u, 9u, 0u);
    glm::uvec2 bits = gpu::rng_next_bits(r);
    const gpu::AliasSlot& s = slots[gpu::alias_slot(n, bits.x)];
    uint32_t brick = gpu::alias_choose(s.own, s.alias, s.threshold, bits.y);
    counts[(brick - 1) / 3] += 1;
  }
  return counts;
}

}  // namespace

TEST(AliasTable, EveryBrickHasTheProbabilityItIsDrawnWith) {
  const std::vector<AliasEntry> entries = logNormalBricks();
  AliasTable d = buildAliasTable(entries);
  ASSERT_EQ(d.slots.size(), kBricks);
  double total = 0, weights = 0, worst = 0;
  for (const AliasEntry& e : entries) weights += e.weight;
  for (size_t i = 0; i < kBricks; ++i) {
    ASSERT_GT(d.probability[i], 0.0) << "brick " << i << " can never be drawn";
    total += d.probability[i];
    // The realised probability stays within the table's rounding of the nominal
    // one. A slot's probability is off by less than 2^-32 and the entry's shares
    // of its slots sum to at most n p + 1: at most 2^-32 (n p + 1). Rounding
    // (and the >= 1 clamp) of a threshold moves a split by at most 2^-32 of a
    // slot of ~1/n, over at most n slots: 2^-32 more, plus the slot error on it.
    // Over (p + 1/n) that is at most n (n p + 3) / (n p + 1) 2^-32 <= 3n 2^-32.
    double nominal = entries[i].weight / weights;
    worst = std::max(worst, std::fabs(d.probability[i] - nominal) / (nominal + 1.0 / kBricks));
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_LT(worst, 3.0 * double(kBricks) / 4294967296.0);
  std::vector<double> observed = drawAlias(d.slots, entries), expected(kBricks);
  for (size_t i = 0; i < kBricks; ++i) expected[i] = d.probability[i] * kDraws;
  test::ChiSquare c = test::chiSquare(observed, expected);
  EXPECT_TRUE(c.passes()) << c.statistic << " against " << c.limit << " at " << c.degreesOfFreedom << " dof";
}

TEST(AliasTable, TheFloatCdfWithA24BitUniformIsDetected) {
  const std::vector<AliasEntry> entries = logNormalBricks();
  double weights = 0;
  for (const AliasEntry& e : entries) weights += e.weight;
  std::vector<float> cdf(kBricks);
  double acc = 0;
  for (size_t i = 0; i < kBricks; ++i) cdf[i] = float(acc += entries[i].weight / weights);
  cdf.back() = 1.0f;
  // Realised: brick i is drawn by the 24-bit u in [cdf[i-1], cdf[i]).
  size_t never = 0;
  std::vector<double> realised(kBricks), nominal(kBricks);
  for (size_t i = 0; i < kBricks; ++i) {
    double lo = i ? std::ceil(double(cdf[i - 1]) * 16777216.0) : 0.0, hi = std::ceil(double(cdf[i]) * 16777216.0);
    realised[i] = std::max(0.0, hi - lo) / 16777216.0;
    nominal[i] = entries[i].weight / weights;
    never += realised[i] == 0.0;
  }
  EXPECT_GT(never, kBricks / 10) << "bricks that the old sampler could never draw";
  // Its draws against the nominal p_V it divided by: the chi-square must fail.
  // Brick i takes the 24-bit values k in [lo_i, hi_i), so counting draws per k
  // and summing over those ranges equals the binary search, without its cost.
  std::vector<uint32_t> perValue(1u << 24, 0u);
  for (uint32_t k = 0; k < kDraws; ++k) {
    gpu::Rng r = gpu::rng_make(k, 0u, 9u, 0u);
    perValue[uint32_t(gpu::rng_next(r) * 16777216.0f)] += 1;
  }
  std::vector<double> observed(kBricks, 0.0), expected(kBricks);
  for (size_t i = 0; i < kBricks; ++i) {
    size_t lo = i ? size_t(std::ceil(double(cdf[i - 1]) * 16777216.0)) : 0, hi = size_t(std::ceil(double(cdf[i]) * 16777216.0));
    for (size_t k = lo; k < hi && k < perValue.size(); ++k) observed[i] += perValue[k];
    expected[i] = nominal[i] * kDraws;
  }
  test::ChiSquare c = test::chiSquare(observed, expected);
  EXPECT_FALSE(c.passes()) << c.statistic << " against " << c.limit << "; never drawable: " << never;
}

// The realised probabilities recomputed from the sampler functions alone: the
// first 32-bit value drawing each slot by bisection over alias_slot, and the
// threshold's meaning from alias_choose at its two sides. Independent of the
// closed-form slot counts in aliasRealisedProbabilities, and exact for every
// entry, including those the chi-square pools.
TEST(AliasTable, RealisedProbabilitiesMatchTheSamplerArithmetic) {
  std::mt19937_64 rng(77);
  std::lognormal_distribution<double> power(0.0, 4.0);
  for (uint32_t n : {1u, 2u, 3u, 7u, 1000u, 99991u}) {
    std::vector<AliasEntry> entries(n);
    for (uint32_t i = 0; i < n; ++i) entries[i] = {i * 5u + 2u, i == 0 ? 1e-300 : power(rng)};
    AliasTable t = buildAliasTable(entries);
    auto firstDrawing = [&](uint64_t s) {  // smallest a with alias_slot(n, a) >= s, in [0, 2^32]
      uint64_t lo = 0, hi = uint64_t(1) << 32;
      while (lo < hi) {
        uint64_t mid = (lo + hi) / 2;
        if (gpu::alias_slot(n, uint32_t(mid)) >= s) hi = mid; else lo = mid + 1;
      }
      return lo;
    };
    std::vector<double> p(n, 0.0);
    const double two32 = 4294967296.0;
    uint64_t start = 0;
    for (uint32_t s = 0; s < n; ++s) {
      uint64_t next = s + 1 < n ? firstDrawing(s + 1) : uint64_t(1) << 32;
      const double slot = double(next - start) / two32;
      start = next;
      const gpu::AliasSlot& e = t.slots[s];
      // Values of b keeping the own entry: alias_choose is own below the threshold, alias from it on.
      uint64_t keep = e.alias == e.own ? uint64_t(1) << 32 : e.threshold;
      if (e.alias != e.own) {
        ASSERT_EQ(gpu::alias_choose(e.own, e.alias, e.threshold, e.threshold - 1u), e.own);
        ASSERT_EQ(gpu::alias_choose(e.own, e.alias, e.threshold, e.threshold), e.alias);
      }
      p[(e.own - 2u) / 5u] += slot * (double(keep) / two32);
      if (e.alias != e.own) p[(e.alias - 2u) / 5u] += slot * (1.0 - double(keep) / two32);
    }
    for (uint32_t i = 0; i < n; ++i) {
      EXPECT_GT(t.probability[i], 0.0) << "n " << n << ", entry " << i;
      EXPECT_NEAR(t.probability[i], p[i], 1e-15 * p[i] + 1e-300) << "n " << n << ", entry " << i;
    }
  }
}
