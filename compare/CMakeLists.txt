# Verification: image metrics, statistics, dump diffs, the Embree oracle, reports (reyes_compare,
# which depends on the dump format and the frame layer, never on a renderer); the backend
# contract (reyes_backend: one render entry point over both renderers); and the `reyes`
# command-line tool that drives both and the checks (reyes_cli).
set(REYES_COMPARE_SOURCES
    src/dump_diff.cpp
    src/dump_diff_model.cpp
    src/dump_diff_report.cpp
    src/error_bounds.cpp
    src/exit_codes.cpp
    src/expectations.cpp
    src/extremes.cpp
    src/extremes_report_html.cpp
    src/frame_warnings.cpp
    src/heatmap.cpp
    src/image_metrics.cpp
    src/oracle.cpp
    src/oracle_moving.cpp
    src/oracle_physical.cpp
    src/oracle_report.cpp
    src/pareto.cpp
    src/peak_memory.cpp
    src/pixel_bounds.cpp
    src/pixel_samples.cpp
    src/rasterizer_soundness.cpp
    src/report_files.cpp
    src/report_html.cpp
    src/report_json.cpp
    src/sample_bounds.cpp
    src/slurm.cpp
    src/ssim.cpp
    src/stats_json.cpp
    src/sweep.cpp
    src/sweep_axes.cpp
    src/sweep_error.cpp
    src/sweep_report.cpp
    src/sweep_report_html.cpp
    src/verify.cpp
    src/verify_index.cpp
    src/welch_test.cpp)
add_library(reyes_compare STATIC ${REYES_COMPARE_SOURCES})
target_include_directories(reyes_compare PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(reyes_compare PUBLIC reyes_io reyes_frame
                      PRIVATE embree TBB::tbb nlohmann_json::nlohmann_json)
target_include_directories(reyes_compare PRIVATE ${STB_INCLUDE_DIR})
# The sweep keys its cached points by the tool version too.
target_compile_definitions(reyes_compare PRIVATE REYES_VERSION="${PROJECT_VERSION}")
reyes_host_flags(reyes_compare)

add_subdirectory(backend)

# The subcommands as a library (tests drive them in-process), and the executable.
set(REYES_CLI_SOURCES
    cli/bench_command.cpp
    cli/diff_command.cpp
    cli/dump_diff_command.cpp
    cli/oracle_command.cpp
    cli/output_paths.cpp
    cli/render_cli.cpp
    cli/render_command.cpp
    cli/render_option_table.cpp
    cli/sweep_command.cpp
    cli/verify_command.cpp)
add_library(reyes_cli STATIC ${REYES_CLI_SOURCES})
target_include_directories(reyes_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(reyes_cli PUBLIC reyes_compare reyes_backend reyes_rib reyes_io
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(reyes_cli PRIVATE REYES_VERSION="${PROJECT_VERSION}")
reyes_host_flags(reyes_cli)

add_executable(reyes cli/main.cpp)
target_link_libraries(reyes PRIVATE reyes_cli)
target_compile_definitions(reyes PRIVATE REYES_VERSION="${PROJECT_VERSION}")
reyes_host_flags(reyes)
set_target_properties(reyes PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
