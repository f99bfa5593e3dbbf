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

EMBER_END_NAMESPACE
#endif
