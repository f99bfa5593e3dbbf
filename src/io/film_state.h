// The film's running sums (double) saved next to an output image, so that an
// interrupted render can be continued exactly: `ember render --resume OUT.exr`
// loads OUT.exr.film and renders the remaining samples with the same seed, and
// the result equals one uninterrupted run (the EXR alone holds float means).
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "shared/gpu_types.h"

namespace ember {

struct FilmState {
  uint32_t spp = 0;               // samples 0 .. spp-1 of every pixel are in the sums
  uint32_t width = 0, height = 0; // the film rectangle's pixels
  std::string settings;           // render/render_identity.h RenderIdentity::serialise(): what must match to resume
  std::vector<gpu::FilmPixel> pixels;
};

std::filesystem::path filmStatePath(const std::filesystem::path& image);
// Atomic (temporary file and rename); throws OutputError.
void writeFilmState(const std::filesystem::path& path, const FilmState& state);
// Throws InputError naming the file when it is missing, truncated or foreign.
FilmState readFilmState(const std::filesystem::path& path);

}  // namespace ember
