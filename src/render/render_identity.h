// The identity of a render: every value its samples depend on, named as in the
// scene file, derived in this one place from the parsed settings and the
// loaded data (content hashes of the brick grid and the environment map), plus
// the film format's version and the build's shader code. A resumed render must
// match it exactly (a film that mixed two renders would be a silent error),
// and the EXR metadata is written from it. What does not change samples (spp,
// time, kernel variant, wave size, output path) is not part of it.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "render/renderer.h"
#include "scene/scene.h"
#include "volume/bricks/brick_shaping.h"

namespace ember {

// Version of the film state's contents and of how samples map to it (sample
// streams, pixel keys); a film of another version is refused.
inline constexpr uint32_t kFilmFormatVersion = 4;  // 3: double-double sums, sample ranges; 4: replicate 0's sums (io/film_state.h)

struct RenderIdentity {
  std::vector<std::pair<std::string, std::string>> fields;  // (dotted name, value), in a fixed order

  // One "name=value" line per field; parse() reads it back (throws InputError on a malformed line).
  std::string serialise() const;
  static RenderIdentity parse(const std::string& text);
  const std::string* find(const std::string& name) const;
};

RenderIdentity renderIdentity(const RenderSettings& settings, const VolumeSpec& volume, const EnvironmentSpec& environment,
                              const BrickGrid& grid);


// The fields that differ, one phrase each ("volume.sigma_t_scale 2 (saved: 1)"), joined by "; ";
// empty when the identities are equal.
std::string describeDifferences(const RenderIdentity& saved, const RenderIdentity& now);

}  // namespace ember
