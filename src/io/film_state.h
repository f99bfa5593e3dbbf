// The film's running sums (double-double, render/film_sums.h) saved next to an
// output image, so that an interrupted render can be continued exactly
// (`ember render --resume OUT.exr` loads OUT.exr.film and renders the remaining
// samples with the same seed; the result equals one uninterrupted run), and
// films of sample ranges rendered apart can be added (`ember merge`). The EXR
// alone holds float means.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "shared/gpu_types.h"

namespace ember {

// Sample indices [first, end) of every pixel.
struct SampleRange {
  uint32_t first = 0, end = 0;
  uint32_t count() const { return end - first; }
  bool operator==(const SampleRange&) const = default;
};

// An adaptive render's state (render/adaptive_sampling.h), saved with its
// film so that it resumes where it stopped. Each pixel's sums hold samples
// [0, n) of its stream (FilmPixel::samples says n).
struct AdaptiveFilm {
  uint32_t tileSize = 0;              // 0: not an adaptive render
  uint32_t refinements = 0;           // re-plans so far
  std::vector<uint32_t> planned;      // per tile (row-major, tileSize^2 pixels): samples of the current plan
  // Per tile, the pilot's noise v_t and cost c_t the plan's shape comes from
  // (render/adaptive_sampling.h; even over the tiles when it renders
  // uniformly). Every stage scales that one shape, so it is kept for a
  // resumed render; empty in films written before it was kept.
  std::vector<float> planNoise, planCost;
  bool empty() const { return tileSize == 0; }
};

struct FilmState {
  uint32_t spp = 0;               // samples per pixel in the sums (the ranges' total)
  std::vector<SampleRange> ranges;  // which: sorted, disjoint; one unless a merge left gaps
  double seconds = 0.0;           // rendering time of the runs that made it, summed
  uint32_t width = 0, height = 0; // the film rectangle's pixels
  std::string settings;           // render/render_identity.h RenderIdentity::serialise(): what must match to resume or merge
  std::vector<gpu::FilmPixel> pixels;
  // Set: an adaptive render, whose pixels hold different counts (ranges is
  // then [0, the largest)); written after the pixels.
  AdaptiveFilm adaptive;
};

// "[0, 64)" or "[0, 16) [32, 64)".
std::string describeRanges(const std::vector<SampleRange>& ranges);

std::filesystem::path filmStatePath(const std::filesystem::path& image);
// Atomic (temporary file and rename); throws OutputError.
void writeFilmState(const std::filesystem::path& path, const FilmState& state);
// Throws InputError naming the file when it is missing, truncated, corrupt,
// foreign or of another film format.
FilmState readFilmState(const std::filesystem::path& path);

}  // namespace ember
