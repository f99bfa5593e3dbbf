#include "sampling/alias_table.h"

#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace ember {

std::vector<double> aliasRealisedProbabilities(const std::vector<gpu::AliasSlot>& slots,
                                               const std::vector<uint32_t>& indices) {
  const uint64_t n = slots.size();
  std::unordered_map<uint32_t, size_t> position;
  position.reserve(indices.size());
  for (size_t i = 0; i < indices.size(); ++i) position[indices[i]] = i;
  std::vector<double> p(indices.size(), 0.0);
  const double two32 = 4294967296.0;
  auto firstA = [n](uint64_t s) { return ((s << 32) + n - 1) / n; };  // ceil(s 2^32 / n): first a drawing slot s
  for (uint64_t s = 0; s < n; ++s) {
    const gpu::AliasSlot& e = slots[s];
    const double slot = double(firstA(s + 1) - firstA(s)) / two32;  // exact: at most 2^32, a power-of-two ratio
    if (e.alias == e.own) {
      p[position.at(e.own)] += slot;
    } else {
      p[position.at(e.own)] += slot * (double(e.threshold) / two32);
      p[position.at(e.alias)] += slot * (1.0 - double(e.threshold) / two32);
    }
  }
  return p;
}

AliasTable buildAliasTable(const std::vector<AliasEntry>& entries) {
  AliasTable d;
  const size_t n = entries.size();
  if (n == 0) return d;
  if (n > 0xFFFFFFFFull) throw std::runtime_error("alias table: more than 2^32 - 1 entries");
  double total = 0.0;
  for (const AliasEntry& e : entries) {
    if (!(e.weight > 0.0) || !std::isfinite(e.weight)) throw std::logic_error("alias table: weights must be positive");
    total += e.weight;
  }
  // Vose: scaled weights q = n w / W; each slot holds its own entry with
  // probability q (< 1) and an alias with the rest, taken from an entry above 1.
  std::vector<double> q(n);
  std::vector<size_t> small, large;
  for (size_t i = 0; i < n; ++i) {
    q[i] = double(n) * entries[i].weight / total;
    (q[i] < 1.0 ? small : large).push_back(i);
  }
  d.slots.resize(n);
  std::vector<double> keep(n, 1.0);
  std::vector<size_t> alias(n);
  for (size_t i = 0; i < n; ++i) alias[i] = i;
  while (!small.empty() && !large.empty()) {
    size_t s = small.back(), l = large.back();
    small.pop_back();
    keep[s] = q[s];
    alias[s] = l;
    q[l] -= 1.0 - q[s];
    if (q[l] < 1.0) {
      large.pop_back();
      small.push_back(l);
    }
  }
  // Leftovers (either list) are 1 up to rounding: they keep their slot whole.
  const double two32 = 4294967296.0;
  std::vector<uint32_t> indices(n);
  for (size_t i = 0; i < n; ++i) {
    gpu::AliasSlot& slot = d.slots[i];
    indices[i] = entries[i].index;
    slot.own = entries[i].index;
    double t = std::round(keep[i] * two32);
    if (alias[i] == i || t >= two32) {
      slot.alias = slot.own;
      slot.threshold = 0xFFFFFFFFu;
    } else {
      slot.alias = entries[alias[i]].index;
      slot.threshold = uint32_t(std::max(t, 1.0));  // an entry never loses its last share of its own slot
    }
  }
  d.probability = aliasRealisedProbabilities(d.slots, indices);
  return d;
}

}  // namespace ember
