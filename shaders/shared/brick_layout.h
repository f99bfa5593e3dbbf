// Where a voxel's channels live inside a brick's block of the voxel pool: a
// block holds the brick's voxels and their apron, 10^3 voxels x fastest.
// Channels are interleaved per voxel (sigma_t, k_e.r, k_e.g, k_e.b), so one
// voxel's four values are adjacent: float 4 words, u16 2 words, u8 1 word.
#ifndef EMBER_BRICK_LAYOUT_H
#define EMBER_BRICK_LAYOUT_H
#include "shared/bindings.h"
#include "shared/language.h"

EMBER_BEGIN_NAMESPACE

EMBER_INLINE uint brick_words_per_voxel(uint storage) {
  return storage == EMBER_STORAGE_FLOAT ? 4u : (storage == EMBER_STORAGE_U16 ? 2u : 1u);
}

// Index in a brick's block of the voxel at apron position a (voxel 8b - 1 + a), a in [0, 9]^3.
EMBER_INLINE uint brick_apron_index(ivec3 a) {
  return uint(a.x + EMBER_BRICK_APRON_SIZE * (a.y + EMBER_BRICK_APRON_SIZE * a.z));
}

EMBER_INLINE uint brick_block_words(uint storage) { return uint(EMBER_BRICK_APRON_VOXELS) * brick_words_per_voxel(storage); }

// Word of channel c of block voxel i (brick_apron_index), relative to the brick's block.
EMBER_INLINE uint brick_voxel_word(uint storage, uint i, uint c) {
  if (storage == EMBER_STORAGE_FLOAT) return i * 4u + c;
  if (storage == EMBER_STORAGE_U16) return i * 2u + (c >> 1u);
  return i;
}

// Bit shift of channel c inside its word (quantised storages).
EMBER_INLINE uint brick_voxel_shift(uint storage, uint c) {
  return storage == EMBER_STORAGE_U16 ? (c & 1u) * 16u : (storage == EMBER_STORAGE_U8 ? c * 8u : 0u);
}

EMBER_INLINE uint brick_quant_mask(uint storage) { return storage == EMBER_STORAGE_U16 ? 0xFFFFu : 0xFFu; }

// The brick table's sparse top level (volume/bricks/brick_table.h): nodes of 4^3
// bricks; a node whose bricks are all empty shares node 0's headers.
#define EMBER_BRICK_NODE_SHIFT 2
#define EMBER_BRICK_NODE_SIZE 4
#define EMBER_BRICK_NODE_BRICKS 64

// Nodes per axis over a table of `brick_dims` bricks.
EMBER_INLINE uvec3 brick_node_dims(uvec3 brick_dims) { return (brick_dims + uvec3(EMBER_BRICK_NODE_SIZE - 1)) >> uint(EMBER_BRICK_NODE_SHIFT); }

// Node of brick b (x fastest) and b's place among its node's headers.
EMBER_INLINE uint brick_node_index(uvec3 node_dims, ivec3 b) {
  uvec3 n = uvec3(b) >> uint(EMBER_BRICK_NODE_SHIFT);
  return n.x + node_dims.x * (n.y + node_dims.y * n.z);
}
EMBER_INLINE uint brick_node_slot(ivec3 b) {
  uvec3 m = uvec3(b) & uvec3(EMBER_BRICK_NODE_SIZE - 1);
  return m.x + uint(EMBER_BRICK_NODE_SIZE) * (m.y + uint(EMBER_BRICK_NODE_SIZE) * m.z);
}

EMBER_END_NAMESPACE
#endif
