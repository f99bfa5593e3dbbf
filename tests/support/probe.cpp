#include "support/probe.h"

#include <array>
#include <cstring>

#include "support/gpu_fixture.h"
#include "render/voxel_pages.h"
#include "shared/brick_layout.h"
#include "vk/compute_passes.h"

namespace ember::test {

namespace {

template <class T>
vkx::Buffer upload(const vkx::Context& ctx, const std::vector<T>& data, const char* name) {
  vkx::Buffer b = ctx.createStorageBuffer(std::max<size_t>(data.size() * sizeof(T), 16), name);
  if (!data.empty()) std::memcpy(b.mapped, data.data(), data.size() * sizeof(T));
  return b;
}

}  // namespace

void runProbe(const char* shader, gpu::FrameConstants fc, const BrickGrid* grid, const EnvironmentLight* environment,
              std::vector<gpu::PathState>& paths, const vkx::SpecConstants& spec) {
  const auto& ctx = gpuContext();
  const uint32_t n = uint32_t(paths.size());
  if (grid) {
    fc.grid = grid->info;
    fc.emission_brick_count = uint32_t(grid->emission.size());
    fc.brick_world_volume = grid->brickWorldVolume;
  }
  if (environment) fc.environment = environment->gpuInfo();
  // The frame's effects as frameEffects() would decide them for this data.
  if (grid && !grid->emission.empty()) fc.effects |= EMBER_EFFECT_EMISSION;
  if (environment) fc.effects |= EMBER_EFFECT_ENVIRONMENT;
  if (environment && environment->isMap()) fc.effects |= EMBER_EFFECT_ENVIRONMENT_MAP;
  if (fc.max_steps == 0) fc.max_steps = 1u << 20;
  // A grid's voxel pages (an empty pool without one: one zero block of the default storage).
  BrickGrid none;
  none.voxels = BlockPool(gpu::brick_block_words(EMBER_STORAGE_FLOAT));
  none.voxels.append(std::vector<uint32_t>(none.voxels.wordsPerBlock(), 0u).data());
  fc.voxel_page_shift = voxelPageShift(ctx, grid ? grid->storage : EMBER_STORAGE_FLOAT);
  VoxelPages pages = uploadVoxelPages(ctx, grid ? *grid : none, fc.voxel_page_shift);
  DeviceBrickTable table =
      uploadBrickTable(ctx, grid ? grid->table : BrickTable{}, grid ? grid->emission : std::vector<gpu::AliasSlot>{});
  if (table.paged()) fc.effects |= EMBER_EFFECT_PAGED_TABLES;
  std::array<vkx::Buffer, EMBER_BINDING_COUNT> b;
  b[EMBER_BINDING_FRAME] = upload(ctx, std::vector<gpu::FrameConstants>{fc}, "frame");
  b[EMBER_BINDING_BRICK_HEADERS] = std::move(table.address);
  b[EMBER_BINDING_BRICK_VOXELS] = std::move(pages.table);
  b[EMBER_BINDING_RAYS] = upload(ctx, paths, "paths");
  b[EMBER_BINDING_FILM] = ctx.createStorageBuffer(64, "film");
  b[EMBER_BINDING_COUNTERS] = ctx.createStorageBuffer(64, "counters");
  b[EMBER_BINDING_PATH_LIST] = ctx.createStorageBuffer(64, "pathList");
  b[EMBER_BINDING_EMISSION] = std::move(table.emission.table);
  bool map = environment && environment->isMap();
  b[EMBER_BINDING_ENVIRONMENT_TEXELS] =
      upload(ctx, map ? environment->texels : std::vector<gpu::EnvironmentTexel>{}, "environmentTexels");
  b[EMBER_BINDING_ENVIRONMENT_ALIAS] = upload(ctx, map ? environment->alias : std::vector<gpu::AliasSlot>{}, "environmentAlias");
  std::array<const vkx::Buffer*, EMBER_BINDING_COUNT> bound{};
  for (uint32_t k = 0; k < EMBER_BINDING_COUNT; ++k) bound[k] = &b[k];
  vkx::ComputePasses passes(ctx, bound);
  ctx.submitAndWait([&](vk::CommandBuffer cb) {
    gpu::PushConstants push{};
    push.path_count = n;
    passes.dispatch(cb, shader, spec, push, n);
    vkx::ComputePasses::hostBarrier(cb);
  });
  std::memcpy(paths.data(), b[EMBER_BINDING_RAYS].mapped, paths.size() * sizeof(gpu::PathState));
}

}  // namespace ember::test
