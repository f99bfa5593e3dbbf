// Embedded SPIR-V of every compute pass, by file stem (shaders/CMakeLists.txt).
#pragma once
#include <cstdint>
#include <span>
#include <string_view>

namespace ember::vkx {
// Empty span when no shader has that name.
std::span<const uint32_t> shaderSpirv(std::string_view name);
// Hash of all embedded SPIR-V: names the on-disk pipeline cache of this build.
uint64_t shaderSetHash();
}  // namespace ember::vkx
