// The environment light on the host: a constant radiance or a lat-long map
// (mapping in shaders/shared/environment_mapping.h), with the table the shaders
// sample it by: an alias table over texels weighted by mean(rgb) x solid angle,
// whose realised probabilities the texels' pdf holds (sampling/alias_table.h).
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "render/image.h"
#include "shared/gpu_types.h"

namespace ember {

struct EnvironmentLight {
  glm::vec3 scale{1.0f};            // constant: the radiance; map: multiplies every texel
  glm::mat3 worldFromEnv{1.0f};     // rotation of the map frame into the world
  uint32_t width = 0, height = 0;   // 0: constant radiance
  std::vector<gpu::EnvironmentTexel> texels;  // row-major, row 0 at the top; pdf = realised density (1/sr)
  std::vector<gpu::AliasSlot> alias;          // over texel indices with weight > 0
  double totalWeight = 0;           // sum of texel weight * solid angle
  std::string description;          // for `ember info` / render's effect lines

  bool isMap() const { return width != 0; }
  gpu::EnvironmentInfo gpuInfo() const;
  // Host mirrors of the shader functions (tests check the GPU against these).
  glm::vec3 radiance(glm::vec3 worldDir) const;
  double pdf(glm::vec3 worldDir) const;  // density over solid angle, as realised by the sampler
  // Probability of drawing texel (column, row), as realised by the sampler.
  double texelProbability(uint32_t column, uint32_t row) const;
};

std::shared_ptr<const EnvironmentLight> constantEnvironment(glm::vec3 radiance);

// From a lat-long image; `where` names the source in errors. Images whose
// tables exceed maxTexels are halved (2x2 box filter, which keeps the mean
// radiance) until they fit; `warn` is told. Throws InputError for negative or
// non-finite texels and for a map that is black everywhere.
std::shared_ptr<EnvironmentLight> environmentFromImage(
    const std::string& where, Image image, glm::vec3 scale, const glm::mat3& worldFromEnv,
    const std::function<void(const std::string&)>& warn, uint64_t maxTexels = uint64_t(1) << 23);

struct EnvironmentSpec;
// The scene's environment light, or null when it has none. Errors name the
// scene file and the field.
std::shared_ptr<const EnvironmentLight> loadEnvironment(const std::filesystem::path& sceneFile, const EnvironmentSpec& spec,
                                                        const std::function<void(const std::string&)>& warn);

// Rotation of the map frame into the world: x, then y, then z (degrees), as volume.transform.
glm::mat3 environmentRotation(glm::vec3 rotateDeg);

}  // namespace ember
