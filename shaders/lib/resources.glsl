// Descriptor set 0 as every pass sees it, and the specialisation constants that
// select filter, storage and estimator (dead branches are compiled away).
#ifndef EMBER_RESOURCES_GLSL
#define EMBER_RESOURCES_GLSL
#extension GL_EXT_scalar_block_layout : require
#extension GL_EXT_shader_explicit_arithmetic_types_float64 : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_buffer_reference : require
#extension GL_GOOGLE_include_directive : require

#include "shared/bindings.h"
#include "shared/gpu_types.h"
#include "shared/sampling.h"
#include "shared/ray_box.h"
#include "shared/rng.h"
#include "shared/path_sequence.h"
#include "shared/luminance.h"
#include "shared/brick_layout.h"
#include "shared/environment_mapping.h"

// Declared from the one list in shared/bindings.h (ids, names, defaults).
#define EMBER_DECLARE_SPEC_CONSTANT(id, glsl_name, host_member, default_value) \
  layout(constant_id = id) const uint glsl_name = default_value;
EMBER_SPEC_CONSTANTS(EMBER_DECLARE_SPEC_CONSTANT)
#undef EMBER_DECLARE_SPEC_CONSTANT

layout(set = 0, binding = EMBER_BINDING_FRAME, scalar) readonly buffer FrameBuffer { FrameConstants frame; };
// Effects present in this frame: compiled away when the pipeline was built
// without them (SPEC_EFFECTS), else the frame's bits (frameEffects() on the host) decide.
bool has_effect(uint bit) { return (SPEC_EFFECTS & frame.effects & bit) != 0u; }
bool has_scattering() { return has_effect(EMBER_EFFECT_SCATTERING); }
bool has_emission() { return has_effect(EMBER_EFFECT_EMISSION); }
bool has_vacuum_emission() { return has_effect(EMBER_EFFECT_VACUUM_EMISSION); }
bool has_environment() { return has_effect(EMBER_EFFECT_ENVIRONMENT); }
bool has_environment_map() { return has_effect(EMBER_EFFECT_ENVIRONMENT_MAP); }
bool has_paged_tables() { return has_effect(EMBER_EFFECT_PAGED_TABLES); }

// The brick table, sparse in two levels (volume/bricks/brick_table.h), read through
// device addresses, its headers in pages (render/voxel_pages.h): a dense
// 2672^3 box's headers exceed one allocation's 2 GiB on lavapipe.
layout(set = 0, binding = EMBER_BINDING_BRICK_HEADERS, scalar) readonly buffer BrickTable { BrickTableAddresses brick_table; };
layout(buffer_reference, scalar, buffer_reference_align = 8) readonly buffer PageAddresses { uint64_t a[]; };
layout(buffer_reference, scalar, buffer_reference_align = 4) readonly buffer BrickHeaderArray { BrickHeader h[]; };
layout(buffer_reference, scalar, buffer_reference_align = 4) readonly buffer BrickNodeArray { uint n[]; };
// Header of brick b (inside the table): its node's first header, then b's place
// in the node; in its page where the headers span several (the page address is
// one more dependent load, compiled away for tables of one page).
BrickHeader brick_at(ivec3 b) {
  uint node = brick_node_index(brick_node_dims(frame.grid.brick_dims), b);
  uint index = BrickNodeArray(brick_table.nodes).n[node] + brick_node_slot(b);
  if (!has_paged_tables()) return BrickHeaderArray(brick_table.headers).h[index];
  uint shift = brick_table.header_page_shift;
  uint64_t page = PageAddresses(brick_table.header_pages).a[index >> shift];
  return BrickHeaderArray(page).h[index & ((1u << shift) - 1u)];
}
// The voxel pool in pages (render/voxel_pages.h), each read through its device
// address, so the pool is not bound by one binding's range (lavapipe: 128 MiB).
layout(set = 0, binding = EMBER_BINDING_BRICK_VOXELS, scalar) readonly buffer VoxelPages { uint64_t voxel_pages[]; };
// A block seen as words, and as whole voxels (all channels in one load: float and u16 storage).
layout(buffer_reference, scalar, buffer_reference_align = 4) readonly buffer VoxelWords { uint w[]; };
layout(buffer_reference, scalar, buffer_reference_align = 16) readonly buffer VoxelWords4 { uvec4 w[]; };
layout(buffer_reference, scalar, buffer_reference_align = 8) readonly buffer VoxelWords2 { uvec2 w[]; };
layout(set = 0, binding = EMBER_BINDING_RAYS, scalar) buffer Paths { PathState paths[]; };
layout(set = 0, binding = EMBER_BINDING_FILM, scalar) buffer Film { FilmPixel film[]; };
layout(set = 0, binding = EMBER_BINDING_COUNTERS, scalar) buffer Counters { uint counters[]; };
// The emission alias table in pages (render/voxel_pages.h): a dense emissive
// 1768^3 box's slots exceed one binding's 128 MiB on lavapipe.
layout(set = 0, binding = EMBER_BINDING_EMISSION, scalar) readonly buffer EmissionPages { uint64_t emission_pages[]; };
layout(buffer_reference, scalar, buffer_reference_align = 4) readonly buffer AliasSlotArray { AliasSlot s[]; };
AliasSlot emission_slot(uint i) {
  if (!has_paged_tables()) return AliasSlotArray(brick_table.emission).s[i];
  uint shift = brick_table.emission_page_shift;
  return AliasSlotArray(emission_pages[i >> shift]).s[i & ((1u << shift) - 1u)];
}
layout(set = 0, binding = EMBER_BINDING_ENVIRONMENT_TEXELS, scalar) readonly buffer EnvironmentTexels { EnvironmentTexel environment_texels[]; };
layout(set = 0, binding = EMBER_BINDING_ENVIRONMENT_ALIAS, scalar) readonly buffer EnvironmentAlias { AliasSlot environment_alias[]; };

layout(set = 0, binding = EMBER_BINDING_PATH_LIST, scalar) buffer PathList { PathListHeader path_list_header; uint path_list[]; };

// shared/gpu_types.h PushConstants (what part of the film and which samples a wave holds).
layout(push_constant, scalar) uniform PushBlock { PushConstants pc; };


// The image pixel (row-major over the camera's whole image: it keys the random
// sequence) of film pixel q (row-major over the film rectangle).
uint image_pixel(uint q) {
  uint w = frame.film_extent.x;
  return (frame.film_origin.y + q / w) * frame.film_size.x + frame.film_origin.x + q % w;
}

layout(buffer_reference, scalar, buffer_reference_align = 4) readonly buffer PixelList { uint p[]; };

// Film pixel j of the wave (0 <= j < range_pixels): consecutive, or from the wave's pixel list.
uint wave_film_pixel(uint j) {
  if (pc.pixel_list != 0ul) return PixelList(pc.pixel_list).p[pc.first_pixel + j];
  return pc.first_pixel + j;
}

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
