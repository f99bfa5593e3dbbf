// One render of a scene into an image, as `ember render` runs it for each
// frame and a farm task runs it for its shard: load the volume (or its brick
// cache), check the render identity against a resumed film, render the sample
// range progressively with checkpoints, write the image, its film state and
// preview (writeRenderOutput, which `ember merge` shares), and the stats.
#pragma once
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>

#include "io/exr.h"
#include "io/film_state.h"
#include "render/render_identity.h"
#include "scene/scene.h"

namespace ember::cli {

struct RenderJob {
  std::string out;                  // the image ("": the resumed one, else <scene name>.exr)
  std::string resume;               // continue this image's film state
  std::string samples;              // "A:B": only these sample indices ("": [0, integrator.spp))
  std::string statsJson, device, kernel = "compacted", cache = "auto", cacheDir;
  int64_t wavePaths = -1;           // -1: the default
  double time = 0.0, writeEvery = 10.0, exposure = 0.0;
  double targetError = 0.0;         // > 0: stop at this estimated relative error (analysis/image_error.h)
  bool adaptive = false;            // with targetError: adaptive sampling (render/adaptive_sampling.h)
  uint32_t tileSize = 8;           // its tiles
  bool progressLines = false;  // --progress-lines: "progress DONE TARGET SECONDS" on stdout (integrations)
  bool quiet = false, noPreview = false, withError = false, allowOldDriver = false, generalKernel = false, profile = false;
  const std::atomic<bool>* stop = nullptr;  // set: stop, write what is there
};

// Renders `scene` (the command line's overrides applied) as `job` says.
// Returns whether it was stopped before its last sample (what it had is written).
bool runRenderJob(const RenderJob& job, const Scene& scene);

// Throws when `out` cannot be written (not .exr, no such folder, not writable).
void checkOutputPath(const std::filesystem::path& out);

// "A:B" (--samples) as the global sample indices [A, B) of every pixel; errors name --samples.
SampleRange parseSampleRange(const std::string& text);

// OUT.exr (the identity's fields as ember:<name>, then `extra`), OUT.exr.film
// and, with `preview`, OUT.exr.png: each written to a temporary file and renamed.
void writeRenderOutput(const std::filesystem::path& out, const Image& image, const FilmState& film,
                       const RenderIdentity& identity, const Attributes& extra, bool withError, bool preview, float exposure);

}  // namespace ember::cli
