// A float RGB image with optional per-pixel standard error of the mean, as read back
// from the film or from an EXR file.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace ember {

struct Image {
  uint32_t width = 0, height = 0;
  std::vector<glm::vec3> rgb;
  // Standard error of the pixel mean (not the variance: squares of tiny radiance
  // values underflow float32). Empty when unknown.
  std::vector<glm::vec3> stdError;

  glm::vec3& at(uint32_t x, uint32_t y) { return rgb[size_t(y) * width + x]; }
  const glm::vec3& at(uint32_t x, uint32_t y) const { return rgb[size_t(y) * width + x]; }
};

}  // namespace ember
