#include "support/sky_map.h"

namespace ember::test {

std::shared_ptr<const EnvironmentLight> skyMap(float sunRadiance) {
  Image img;
  img.width = kSkyWidth;
  img.height = kSkyHeight;
  img.rgb.resize(kSkyWidth * kSkyHeight);
  for (uint32_t y = 0; y < kSkyHeight; ++y)
    for (uint32_t x = 0; x < kSkyWidth; ++x) {
      float sky = 0.2f + 0.05f * float(kSkyHeight - y) + 0.02f * float(x % 5);
      bool sun = x >= 8 && x <= 11 && (y == 3 || y == 4);
      img.at(x, y) = y == kSkyBlackRow ? glm::vec3(0.0f) : sun ? glm::vec3(sunRadiance) : glm::vec3(sky, 0.8f * sky, 1.2f * sky);
    }
  return environmentFromImage("sky", img, glm::vec3(1.5f, 1.0f, 0.5f), environmentRotation({20, 35, -10}), nullptr);
}

}  // namespace ember::test
