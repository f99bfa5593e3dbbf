include(GoogleTest)

# CPU-only tests.
add_executable(ember_unit_tests
  unit/gpu_types_test.cpp
  unit/brick_grid_test.cpp
  unit/brick_table_test.cpp
  unit/velocity_cells_test.cpp
  unit/scene_test.cpp
  unit/rng_test.cpp
  unit/phase_test.cpp
  unit/environment_light_test.cpp
  unit/alias_table_test.cpp
  unit/emission_conventions_test.cpp
  unit/ray_box_test.cpp
  unit/wave_plan_test.cpp
  unit/adaptive_plan_test.cpp
  unit/render_identity_test.cpp
  unit/contract_test.cpp
  unit/frame_pattern_test.cpp
  unit/grid_names_test.cpp
  unit/path_sequence_test.cpp
  unit/brick_cache_guard_test.cpp
  unit/velocity_source_test.cpp)
target_include_directories(ember_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ember_unit_tests PRIVATE ember_core GTest::gtest_main)
target_compile_definitions(ember_unit_tests PRIVATE EMBER_CMAKE_COMMAND="${CMAKE_COMMAND}"
                           EMBER_BUILDER_HASH_SCRIPT="${CMAKE_SOURCE_DIR}/cmake/brick_builder_hash.cmake")
gtest_discover_tests(ember_unit_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit TIMEOUT 120)

# The brick cache reader's tests again, with the reader and the builder compiled
# under AddressSanitizer and UBSan (issue 31): a crafted cache that reads out of
# bounds fails here even where it happens not to crash. The sanitized objects
# come before ember_core on the link line, so the archive's own copies of them
# are never pulled in; the rest of ember_core stays uninstrumented (ASan allows it).
add_executable(ember_cache_sanitized_tests
  unit/brick_cache_guard_test.cpp
  ${PROJECT_SOURCE_DIR}/src/volume/cache/brick_cache.cpp
  ${PROJECT_SOURCE_DIR}/src/volume/bricks/brick_grid.cpp
  ${PROJECT_SOURCE_DIR}/src/volume/bricks/brick_table.cpp
  ${PROJECT_SOURCE_DIR}/src/volume/bricks/block_pool.cpp)
add_dependencies(ember_cache_sanitized_tests ember_core)  # brick_cache.cpp includes its generated builder hash
target_include_directories(ember_cache_sanitized_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/src/generated)
set(ember_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all)
target_compile_options(ember_cache_sanitized_tests PRIVATE ${ember_sanitizers} -fno-omit-frame-pointer)
target_link_options(ember_cache_sanitized_tests PRIVATE ${ember_sanitizers})
target_link_libraries(ember_cache_sanitized_tests PRIVATE ember_core GTest::gtest_main)
target_compile_definitions(ember_cache_sanitized_tests PRIVATE EMBER_CMAKE_COMMAND="${CMAKE_COMMAND}"
                           EMBER_BUILDER_HASH_SCRIPT="${CMAKE_SOURCE_DIR}/cmake/brick_builder_hash.cmake")
gtest_discover_tests(ember_cache_sanitized_tests DISCOVERY_MODE PRE_TEST TEST_PREFIX "Sanitized."
                     PROPERTIES LABELS unit TIMEOUT 300)

# Tests on the Vulkan device (lavapipe in CI) with validation on: any
# validation message fails the test. Environment goes through the emulator
# because gtest_discover_tests keeps only one ENVIRONMENT entry on CMake 3.25.
add_executable(ember_gpu_tests
  gpu/canary_test.cpp
  gpu/estimator_test.cpp
  gpu/motion_test.cpp
  gpu/determinism_test.cpp
  gpu/replicate_error_test.cpp
  gpu/equilibrium_test.cpp
  gpu/technique_agreement_test.cpp
  gpu/environment_test.cpp
  gpu/emission_sampling_test.cpp
  gpu/shadow_transmittance_test.cpp
  gpu/voxel_pages_test.cpp
  gpu/environment_sampling_test.cpp
  gpu/study_1d_test.cpp
  gpu/hard_cases_test.cpp
  gpu/emission_beyond_density_test.cpp
  gpu/film_size_test.cpp
  gpu/grid_placement_test.cpp
  support/gpu_fixture.cpp
  support/probe.cpp
  support/sky_map.cpp
  support/reference_ray.cpp)
target_include_directories(ember_gpu_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ember_gpu_tests PRIVATE ember_core GTest::gtest_main)
set_target_properties(ember_gpu_tests PROPERTIES
  CROSSCOMPILING_EMULATOR "${CMAKE_COMMAND};-E;env;EMBER_VALIDATION=1;LP_NUM_THREADS=2;EMBER_CACHE_DIR=${CMAKE_BINARY_DIR}/test-brick-cache")
gtest_discover_tests(ember_gpu_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS gpu TIMEOUT 600)

# Volumes and scenes the CLI tests use, made by the ember binary itself.
add_executable(ember_make_test_vdbs support/make_test_vdbs.cpp)
target_link_libraries(ember_make_test_vdbs PRIVATE ember_core)
set(EMBER_TEST_SCENES ${CMAKE_BINARY_DIR}/test-scenes)
add_test(NAME make_test_scenes
  COMMAND ${CMAKE_COMMAND} -DEMBER=$<TARGET_FILE:ember> -DMAKE_VDBS=$<TARGET_FILE:ember_make_test_vdbs>
          -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${EMBER_TEST_SCENES} -P ${CMAKE_CURRENT_SOURCE_DIR}/support/make_test_scenes.cmake)
set_tests_properties(make_test_scenes PROPERTIES FIXTURES_SETUP test_scenes LABELS cli TIMEOUT 300)

add_executable(ember_cli_tests cli/bad_input_test.cpp cli/render_test.cpp cli/converge_test.cpp cli/faults_test.cpp
  cli/fuzz_input_test.cpp cli/vdb_inputs_test.cpp cli/brick_cache_test.cpp cli/merge_test.cpp cli/slurm_test.cpp cli/target_error_test.cpp cli/adaptive_test.cpp
  cli/cycles_reference_test.cpp
  support/reference_ray.cpp)
target_link_libraries(ember_cli_tests PRIVATE ember_core GTest::gtest_main)
target_include_directories(ember_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ember_cli_tests PRIVATE
  EMBER_BINARY="$<TARGET_FILE:ember>"
  EMBER_TEST_SCENES="${EMBER_TEST_SCENES}"
  EMBER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  EMBER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(ember_cli_tests PROPERTIES
  CROSSCOMPILING_EMULATOR "${CMAKE_COMMAND};-E;env;EMBER_VALIDATION=1;LP_NUM_THREADS=2;EMBER_CACHE_DIR=${CMAKE_BINARY_DIR}/test-brick-cache")
gtest_discover_tests(ember_cli_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS cli TIMEOUT 600 FIXTURES_REQUIRED test_scenes)

# The Blender add-on (integrations/blender) run by Debian's Blender, headless: a .blend built by the
# test exports, renders with ember and matches Cycles' render of it (tests/blender/addon_test.py).
# Skipped where Blender is not installed; scripts/install-deps.sh installs it.
find_program(EMBER_BLENDER blender)
add_test(NAME blender_addon
  COMMAND ${CMAKE_COMMAND} -DBLENDER=${EMBER_BLENDER} -DEMBER=$<TARGET_FILE:ember>
          -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/blender/addon_test.py -DVDB=${EMBER_TEST_SCENES}/explosion-blender32.vdb
          -DOUT=${CMAKE_BINARY_DIR}/blender-addon-test -P ${CMAKE_CURRENT_SOURCE_DIR}/blender/run_addon_test.cmake)
set_tests_properties(blender_addon PROPERTIES LABELS cli TIMEOUT 600 FIXTURES_REQUIRED test_scenes
  SKIP_REGULAR_EXPRESSION "the add-on test is skipped"
  ENVIRONMENT "LP_NUM_THREADS=2;EMBER_VALIDATION=1")
