add_library(ember_core STATIC
  vk/context.cpp
  vk/compute_passes.cpp
  vk/pass_profiler.cpp
  vk/pipeline_cache.cpp
  scene/scene.cpp
  scene/motion.cpp
  scene/effects.cpp
  scene/frame_pattern.cpp
  volume/bricks/volume_field.cpp
  volume/bricks/block_pool.cpp
  volume/cache/brick_cache.cpp
  volume/loading/volume_loading.cpp
  volume/emission/blackbody.cpp
  volume/emission/cie_1931.cpp
  volume/vdb/grid_names.cpp
  volume/vdb/vdb_loader.cpp
  volume/vdb/grid_resampling.cpp
  volume/motion/velocity_cells.cpp
  volume/bricks/brick_table.cpp
  volume/bricks/brick_grid.cpp
  volume/bricks/brick_shaping.cpp
  sampling/alias_table.cpp
  volume/vdb/procedural.cpp
  light/environment_light.cpp
  render/renderer.cpp
  render/wave_plan.cpp
  render/render_identity.cpp
  render/progressive.cpp
  render/adaptive_sampling.cpp
  render/voxel_pages.cpp
  io/atomic_file.cpp
  system/host_resources.cpp
  io/exr.cpp
  io/film_state.cpp
  analysis/image_metrics.cpp
  analysis/image_error.cpp
  analysis/replicate_error.cpp
  analysis/convergence.cpp
  analysis/study_1d.cpp)
target_include_directories(ember_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The brick builder's own hash, part of every brick cache's key (cmake/brick_builder_hash.cmake).
# Everything a cache's bytes can depend on: the volume layer (readers, builder,
# the cache's own format), sampling (the emission table) and the shared layouts.
file(GLOB_RECURSE brick_builder_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/volume/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/volume/*.h
  ${CMAKE_CURRENT_SOURCE_DIR}/sampling/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sampling/*.h
  ${PROJECT_SOURCE_DIR}/shaders/shared/*.h)
list(SORT brick_builder_sources)
string(REPLACE ";" "|" brick_builder_list "${brick_builder_sources}")
set(brick_builder_header ${CMAKE_CURRENT_BINARY_DIR}/generated/brick_builder_hash.h)
add_custom_command(OUTPUT ${brick_builder_header}
  COMMAND ${CMAKE_COMMAND} -DOUT=${brick_builder_header} -DROOT=${PROJECT_SOURCE_DIR} -DFILES=${brick_builder_list}
          -P ${PROJECT_SOURCE_DIR}/cmake/brick_builder_hash.cmake
  DEPENDS ${brick_builder_sources} ${PROJECT_SOURCE_DIR}/cmake/brick_builder_hash.cmake
  COMMENT "Hashing the brick builder's sources" VERBATIM)
target_sources(ember_core PRIVATE ${brick_builder_header})
target_include_directories(ember_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(ember_core PUBLIC
  ember_shaders ember_shared_headers Vulkan::Vulkan OpenVDB::openvdb OpenImageIO::OpenImageIO
  glm::glm nlohmann_json::nlohmann_json fmt::fmt Threads::Threads PkgConfig::XXHASH)


add_executable(ember
  main.cpp
  cli/render.cpp
  cli/info.cpp
  cli/compare.cpp
  cli/mkvol.cpp
  cli/converge.cpp
  cli/study_1d.cpp
  cli/bench.cpp
  cli/merge.cpp
  cli/render_job.cpp
  cli/python.cpp)
target_link_libraries(ember PRIVATE ember_core)
target_compile_definitions(ember PRIVATE EMBER_TOOLS_DIR="${CMAKE_SOURCE_DIR}/tools")
set_target_properties(ember PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
