# One GoogleTest executable per CTest label; every tests/<label>/*_test.cpp joins it.
find_package(GTest REQUIRED)
include(GoogleTest)

set(REYES_FIXTURES_DIR ${PROJECT_SOURCE_DIR}/fixtures)

# What the fuzzers drive; the unit suite replays the kept findings through it.
add_library(reyes_fuzz_targets STATIC fuzz/fuzz_targets.cpp)
target_include_directories(reyes_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
target_link_libraries(reyes_fuzz_targets PUBLIC reyes_rib reyes_io)
reyes_host_flags(reyes_fuzz_targets)
if(REYES_FUZZ)
  add_subdirectory(fuzz)
endif()
foreach(label unit oracle regression gpu slow)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${label}/*_test.cpp)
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
                        OpenEXR::OpenEXR)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             ${CMAKE_CURRENT_SOURCE_DIR}/support ${GLM_INCLUDE_DIR})
  target_compile_definitions(${target} PRIVATE REYES_FIXTURES_DIR="${REYES_FIXTURES_DIR}"
                             REYES_BINARY_DIR="${CMAKE_BINARY_DIR}"
                             REYES_FUZZ_REGRESSIONS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions"
                             REYES_BIN="$<TARGET_FILE:reyes>")
  add_dependencies(${target} reyes)
  reyes_host_flags(${target})
  set(timeout 600)
  if(label STREQUAL "slow")
    set(timeout 1800)
  endif()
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
