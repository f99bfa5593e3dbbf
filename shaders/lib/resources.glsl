// Descriptor set 0 as every pass sees it, and the specialisation constants that
// select filter, storage and estimator (dead branches are compiled away).
#ifndef EMBER_RESOURCES_GLSL
#define EMBER_RESOURCES_GLSL
#extension GL_EXT_scalar_block_layout : require
#extension GL_EXT_shader_explicit_arithmetic_types_float64 : require
#extension GL_GOOGLE_include_directive : require

#include "shared/bindings.h"
#include "shared/gpu_types.h"
#include "shared/sampling.h"
#include "shared/ray_box.h"
#include "shared/rng.h"
#include "shared/brick_layout.h"
#include "shared/environment_mapping.h"

layout(constant_id = EMBER_SPEC_FILTER) const uint SPEC_FILTER = EMBER_FILTER_TRILINEAR;
layout(constant_id = EMBER_SPEC_STORAGE) const uint SPEC_STORAGE = EMBER_STORAGE_FLOAT;
layout(constant_id = EMBER_SPEC_ESTIMATOR) const uint SPEC_ESTIMATOR = EMBER_ESTIMATOR_LINE;
layout(constant_id = EMBER_SPEC_COMBINED_WEIGHT) const uint SPEC_COMBINED_WEIGHT = EMBER_WEIGHT_MAJORANT;
layout(constant_id = EMBER_SPEC_TECHNIQUE) const uint SPEC_TECHNIQUE = EMBER_TECHNIQUE_PT;
layout(constant_id = EMBER_SPEC_EFFECTS) const uint SPEC_EFFECTS = EMBER_EFFECTS_ALL;

layout(set = 0, binding = EMBER_BINDING_FRAME, scalar) readonly buffer FrameBuffer { FrameConstants frame; };
layout(set = 0, binding = EMBER_BINDING_BRICK_HEADERS, scalar) readonly buffer BrickHeaders { BrickHeader brick_headers[]; };
layout(set = 0, binding = EMBER_BINDING_BRICK_VOXELS, scalar) readonly buffer BrickVoxels { uint brick_voxels[]; };
// The same pool seen as whole voxels (all channels in one load): float and u16 storage.
layout(set = 0, binding = EMBER_BINDING_BRICK_VOXELS, scalar) readonly buffer BrickVoxels4 { uvec4 brick_voxels4[]; };
layout(set = 0, binding = EMBER_BINDING_BRICK_VOXELS, scalar) readonly buffer BrickVoxels2 { uvec2 brick_voxels2[]; };
layout(set = 0, binding = EMBER_BINDING_RAYS, scalar) buffer Paths { PathState paths[]; };
layout(set = 0, binding = EMBER_BINDING_FILM, scalar) buffer Film { FilmPixel film[]; };
layout(set = 0, binding = EMBER_BINDING_COUNTERS, scalar) buffer Counters { uint counters[]; };
layout(set = 0, binding = EMBER_BINDING_EMISSION, scalar) readonly buffer EmissionAlias { AliasSlot emission_bricks[]; };
layout(set = 0, binding = EMBER_BINDING_ENVIRONMENT_TEXELS, scalar) readonly buffer EnvironmentTexels { EnvironmentTexel environment_texels[]; };
layout(set = 0, binding = EMBER_BINDING_ENVIRONMENT_ALIAS, scalar) readonly buffer EnvironmentAlias { AliasSlot environment_alias[]; };

layout(set = 0, binding = EMBER_BINDING_PATH_LIST, scalar) buffer PathList { PathListHeader path_list_header; uint path_list[]; };

layout(push_constant, scalar) uniform PushConstants {
  uint sample_index;       // first sample index of this wave
  uint path_count;         // path slots of this wave: pixels x samples per pixel in the wave (slot = pixel + k * pixels)
  uint compacted;          // 1: per-path passes run over path_list (indirect dispatch), 0: over every path slot
} pc;

// Effects present in this frame: compiled away when the pipeline was built
// without them, else decided by the frame's data.
bool has_scattering() {
  return (SPEC_EFFECTS & EMBER_EFFECT_SCATTERING) != 0u && max(frame.albedo.x, max(frame.albedo.y, frame.albedo.z)) > 0.0;
}
bool has_emission() { return (SPEC_EFFECTS & EMBER_EFFECT_EMISSION) != 0u && frame.emission_brick_count > 0u; }
bool has_vacuum_emission() { return (SPEC_EFFECTS & EMBER_EFFECT_VACUUM_EMISSION) != 0u && frame.vacuum_emission != 0u; }
bool has_environment() { return (SPEC_EFFECTS & EMBER_EFFECT_ENVIRONMENT) != 0u && frame.environment.present != 0u; }
bool has_environment_map() {
  return (SPEC_EFFECTS & EMBER_EFFECT_ENVIRONMENT_MAP) != 0u && frame.environment.size.x != 0u;
}

uint film_pixel_count() { return frame.film_size.x * frame.film_size.y; }

// The path slot of this invocation in a per-path pass, or false when it has none.
bool path_slot(out uint i) {
  uint slot = gl_GlobalInvocationID.x;
  if (pc.compacted != 0u) {
    if (slot >= path_list_header.count) return false;
    i = path_list[slot];
    return true;
  }
  i = slot;
  return slot < pc.path_count;
}

#endif
