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

struct FilmState {
  uint32_t spp = 0;               // samples per pixel in the sums (the ranges' total)
  std::vector<SampleRange> ranges;  // which: sorted, disjoint; one unless a merge left gaps
  double seconds = 0.0;           // rendering time of the runs that made it, summed
  uint32_t width = 0, height = 0; // the film rectangle's pixels
  std::string settings;           // render/render_identity.h RenderIdentity::serialise(): what must match to resume or merge
  std::vector<gpu::FilmPixel> pixels;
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
