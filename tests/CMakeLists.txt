# One GoogleTest executable per CTest label; every tests/<label>/*_test.cpp joins it.
find_package(GTest REQUIRED)
include(GoogleTest)

set(REYES_FIXTURES_DIR ${PROJECT_SOURCE_DIR}/fixtures)

# The CPU stand-in for the GPU production build's arithmetic (docs/verification.md section 7):
# this tree's `reyes` built again with FMA contraction (-march=x86-64-v3 -ffp-contract=fast),
# into build/fma-standin. The error-model tests compare it with this build and with double.
# It runs on x86-64 machines with AVX2 and FMA; the tests skip, saying so, elsewhere.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-march=x86-64-v3 -ffp-contract=fast" REYES_HAVE_FMA_FLAGS)
option(REYES_FMA_STANDIN "Build the FMA-contraction stand-in of reyes for the error-model tests"
       ${REYES_HAVE_FMA_FLAGS})
set(REYES_FMA_BIN "")
if(REYES_FMA_STANDIN AND NOT REYES_VERIFICATION_BUILD)
  include(ExternalProject)
  set(REYES_FMA_DIR ${CMAKE_BINARY_DIR}/fma-standin)
  ExternalProject_Add(reyes_fma_standin
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${REYES_FMA_DIR}
    CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DREYES_ENABLE_CUDA=OFF -DBUILD_TESTING=OFF
               -DREYES_WERROR=${REYES_WERROR} "-DCMAKE_CXX_FLAGS=-march=x86-64-v3 -ffp-contract=fast"
    BUILD_COMMAND ${CMAKE_COMMAND} --build ${REYES_FMA_DIR} --target reyes
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    USES_TERMINAL_BUILD ON)
  set(REYES_FMA_BIN ${REYES_FMA_DIR}/bin/reyes)
endif()

# What the fuzzers drive; the unit suite replays the kept findings through it.
add_library(reyes_fuzz_targets STATIC fuzz/fuzz_targets.cpp)
target_include_directories(reyes_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
target_link_libraries(reyes_fuzz_targets PUBLIC reyes_rib reyes_io)
reyes_host_flags(reyes_fuzz_targets)
if(REYES_FUZZ)
  add_subdirectory(fuzz)
endif()
# The suites, each a list of its test files by name (a new test file is a reviewed change).
set(REYES_UNIT_TESTS
    unit/architecture_test.cpp
    unit/backend_contract_test.cpp
    unit/basis_conversion_test.cpp
    unit/bezier_test.cpp
    unit/bound_test.cpp
    unit/corner_selection_test.cpp
    unit/corrupt_inputs_test.cpp
    unit/crack_free_test.cpp
    unit/displacement_test.cpp
    unit/dump_diff_fields_test.cpp
    unit/dump_diff_test.cpp
    unit/dump_integrity_test.cpp
    unit/expectations_test.cpp
    unit/extremes_test.cpp
    unit/fill_rule_test.cpp
    unit/float_error_test.cpp
    unit/fuzz_regressions_test.cpp
    unit/image_io_test.cpp
    unit/image_metrics_test.cpp
    unit/metric_reference_test.cpp
    unit/motion_sampling_test.cpp
    unit/nurbs_test.cpp
    unit/output_paths_test.cpp
    unit/pareto_test.cpp
    unit/pipeline_test.cpp
    unit/pixel_filter_test.cpp
    unit/pixel_output_test.cpp
    unit/polygon_test.cpp
    unit/primitive_variables_test.cpp
    unit/render_command_test.cpp
    unit/render_option_table_test.cpp
    unit/resource_limits_test.cpp
    unit/rib_basis_test.cpp
    unit/rib_displacement_test.cpp
    unit/rib_motion_test.cpp
    unit/rib_numeric_test.cpp
    unit/rib_parser_test.cpp
    unit/rib_quadric_test.cpp
    unit/rib_subdivision_test.cpp
    unit/sample_strata_test.cpp
    unit/sampler_test.cpp
    unit/shading_grid_test.cpp
    unit/shading_pixels_test.cpp
    unit/stage_progress_test.cpp
    unit/subdivision_test.cpp
    unit/sweep_axes_test.cpp
    unit/sweep_error_test.cpp
    unit/warnings_test.cpp
    unit/welch_test_test.cpp)
set(REYES_ORACLE_TESTS
    oracle/displacement_oracle_test.cpp
    oracle/motion_oracle_test.cpp
    oracle/motion_times_test.cpp
    oracle/oracle_fixtures_test.cpp
    oracle/planted_faults_test.cpp
    oracle/quadric_oracle_test.cpp
    oracle/subdivision_oracle_test.cpp
    oracle/watertight_test.cpp)
set(REYES_REGRESSION_TESTS
    regression/bucket_rows_test.cpp
    regression/error_model_test.cpp
    regression/extremes_test.cpp
    regression/model_power_test.cpp
    regression/motion_extremes_test.cpp
    regression/motion_statistics_test.cpp
    regression/rasterizer_soundness_test.cpp
    regression/report_html_test.cpp
    regression/slurm_test.cpp
    regression/sweep_test.cpp
    regression/teapot_reference_test.cpp
    regression/thread_count_test.cpp
    regression/verify_fixtures_test.cpp
    regression/verify_scenes_test.cpp
    regression/verify_should_fail_test.cpp
    regression/welch_render_test.cpp)
set(REYES_GPU_TESTS
    gpu/gpu_bands_test.cpp
    gpu/gpu_error_model_test.cpp
    gpu/gpu_faults_test.cpp
    gpu/gpu_motion_test.cpp
    gpu/gpu_renderer_test.cpp)
foreach(label unit oracle regression gpu)
  string(TOUPPER ${label} _upper)
  set(sources ${REYES_${_upper}_TESTS})
  if(NOT sources)
    continue()
  endif()
  if(label STREQUAL "gpu" AND NOT TARGET reyes_gpu)
    message(STATUS "GPU tests not built: no CUDA compiler (REYES_ENABLE_CUDA is OFF)")
    continue()
  endif()
  set(target reyes_${label}_tests)
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE reyes_cli reyes_backend reyes_compare reyes_rib
                        reyes_cpu reyes_io reyes_fuzz_targets GTest::gtest_main TBB::tbb
                        OpenEXR::OpenEXR OpenSubdiv::osdCPU embree)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             ${CMAKE_CURRENT_SOURCE_DIR}/support ${GLM_INCLUDE_DIR})
  target_compile_definitions(${target} PRIVATE REYES_FIXTURES_DIR="${REYES_FIXTURES_DIR}"
                             REYES_BINARY_DIR="${CMAKE_BINARY_DIR}"
                             REYES_FUZZ_REGRESSIONS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions"
                             REYES_BIN="$<TARGET_FILE:reyes>"
                             REYES_FMA_BIN="${REYES_FMA_BIN}"
                             REYES_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
  add_dependencies(${target} reyes)
  if(TARGET reyes_fma_standin AND label STREQUAL "regression")
    add_dependencies(${target} reyes_fma_standin)  # StandIn runs it
  endif()
  reyes_host_flags(${target})
  set(timeout 600)
  gtest_discover_tests(${target} PROPERTIES LABELS ${label} TIMEOUT ${timeout}
                       DISCOVERY_TIMEOUT 120)
endforeach()

# The reference's own synchronization, tested on plain threads, for ThreadSanitizer:
# scripts/sanitize tsan builds only this (docs/reliability.md says why the oneTBB-parallel
# stages are not in it).
add_executable(reyes_threaded_tests EXCLUDE_FROM_ALL unit/stage_progress_test.cpp)
target_link_libraries(reyes_threaded_tests PRIVATE reyes_frame GTest::gtest_main)
target_include_directories(reyes_threaded_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
reyes_host_flags(reyes_threaded_tests)

# Writes fixtures/plateau_height.exr from its formula (tests/support/height_map_fixture.h).
add_executable(make_height_map EXCLUDE_FROM_ALL tools/make_height_map.cpp)
target_link_libraries(make_height_map PRIVATE reyes_io)
target_include_directories(make_height_map PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
reyes_host_flags(make_height_map)
