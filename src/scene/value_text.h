// Scene values as exact text, as render identities and brick cache keys name
// them: floats in their shortest exact form, so equal text means equal value.
#pragma once
#include <cstdint>
#include <string>

#include <fmt/format.h>
#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace ember::value_text {

// Float values round-trip exactly ({} prints the shortest exact form).
inline std::string value(float v) { return fmt::format("{}", v); }
inline std::string value(uint32_t v) { return fmt::format("{}", v); }
inline std::string value(bool v) { return v ? "true" : "false"; }
inline std::string value(const glm::vec3& v) { return fmt::format("{} {} {}", v.x, v.y, v.z); }
inline std::string value(const glm::mat4& m) {
  std::string s;
  const float* p = glm::value_ptr(m);
  for (int i = 0; i < 16; ++i) s += (i ? " " : "") + fmt::format("{}", p[i]);
  return s;
}

}  // namespace ember::value_text
