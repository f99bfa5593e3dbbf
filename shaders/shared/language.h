// The only file that asks "C++ or GLSL?". Everything else in shaders/shared/ is
// written once in the common dialect (plain structs, free functions, glm/GLSL
// vector names) and compiled by both the host compiler and glslang.
#ifndef EMBER_LANGUAGE_H
#define EMBER_LANGUAGE_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>
#define EMBER_BEGIN_NAMESPACE namespace ember { namespace gpu { using namespace glm; using uint = std::uint32_t;
#define EMBER_END_NAMESPACE } }
#define EMBER_INOUT(T) T&
#define EMBER_INLINE inline
#else
#define EMBER_BEGIN_NAMESPACE
#define EMBER_END_NAMESPACE
#define EMBER_INOUT(T) inout T
#define EMBER_INLINE
#endif

#endif
