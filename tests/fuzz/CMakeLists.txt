# libFuzzer executables (REYES_FUZZ=ON, with clang): fuzz_rib, fuzz_dump, fuzz_exr. The library
# they drive (reyes_fuzz_targets) is built with the tests too, so the unit suite replays every
# kept finding (tests/unit/fuzz_regressions_test.cpp). scripts/fuzz builds and runs them.
foreach(target rib dump exr)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE reyes_fuzz_targets)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
