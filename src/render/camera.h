// Camera parameters for the GPU from the scene's camera description.
#pragma once
#include "scene/scene.h"
#include "shared/gpu_types.h"

namespace ember {

inline gpu::CameraParams makeCameraParams(const CameraSpec& c, uint32_t width, uint32_t height) {
  gpu::CameraParams p{};
  p.position = c.position;
  p.forward = glm::normalize(c.lookAt - c.position);
  p.right = glm::normalize(glm::cross(p.forward, c.up));
  p.up = glm::cross(p.right, p.forward);
  p.tan_half_fov = std::tan(glm::radians(c.fovDeg) * 0.5f);
  p.aspect = float(width) / float(height);
  p.ortho_half_height = 0.5f * c.orthoHeight;
  p.projection = c.projection;
  return p;
}

}  // namespace ember
