# The shared layer both renderers link (core, scene, frame, io) and the CPU reference renderer
# (cpu). Each target has its own include root, so a layer can only include what it links:
#
#   reyes_core   host-device math and per-item stage functions (header-only, includes only core)
#   reyes_scene  the scene model (plain data)            -> core
#   reyes_rib    the RIB reader                          -> scene (and io, for height maps)
#   reyes_frame  settings, frame output, stage data, stats, frame setup -> scene
#   reyes_io     EXR, PNG and dump files                 -> frame
#   reyes_cpu    the CPU reference pipeline on oneTBB    -> frame
#
# docs/architecture.md draws the layers.
add_library(reyes_core INTERFACE)
target_include_directories(reyes_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/core/include)
target_compile_features(reyes_core INTERFACE cxx_std_17)

add_library(reyes_scene INTERFACE)
target_include_directories(reyes_scene INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/scene/include)
target_link_libraries(reyes_scene INTERFACE reyes_core)

# RIB parser: text -> reyes::Scene (host only; uses GLM for transforms).
set(REYES_RIB_SOURCES
    scene/rib/attributes.cpp
    scene/rib/basis.cpp
    scene/rib/displacement_requests.cpp
    scene/rib/geometry.cpp
    scene/rib/mesh_arguments.cpp
    scene/rib/motion.cpp
    scene/rib/motion_requests.cpp
    scene/rib/nurbs.cpp
    scene/rib/nurbs_bezier.cpp
    scene/rib/options.cpp
    scene/rib/parser.cpp
    scene/rib/points.cpp
    scene/rib/polygon_triangulation.cpp
    scene/rib/polygons.cpp
    scene/rib/quadric_patches.cpp
    scene/rib/quadrics.cpp
    scene/rib/request.cpp
    scene/rib/subdivision.cpp
    scene/rib/subdivision_patches.cpp
    scene/rib/tokenizer.cpp
    scene/rib/transforms.cpp)
add_library(reyes_rib STATIC ${REYES_RIB_SOURCES})
target_link_libraries(reyes_rib PUBLIC reyes_scene PRIVATE OpenSubdiv::osdCPU)
target_include_directories(reyes_rib PRIVATE ${GLM_INCLUDE_DIR})
reyes_host_flags(reyes_rib)

# The frame layer: what every backend fills and derives the same way.
set(REYES_FRAME_SOURCES
    frame/src/frame_setup.cpp
    frame/src/progress.cpp
    frame/src/resource_limits.cpp)
add_library(reyes_frame STATIC ${REYES_FRAME_SOURCES})
target_include_directories(reyes_frame PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/frame/include)
target_link_libraries(reyes_frame PUBLIC reyes_scene)
set_target_properties(reyes_frame PROPERTIES POSITION_INDEPENDENT_CODE ON)
reyes_host_flags(reyes_frame)

# Images (EXR through OpenEXR, PNG previews through stb) and per-stage dumps.
set(REYES_IO_SOURCES
    io/src/dump.cpp
    io/src/dump_validate.cpp
    io/src/exr_io.cpp
    io/src/png_io.cpp)
add_library(reyes_io STATIC ${REYES_IO_SOURCES})
target_include_directories(reyes_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/io/include)
target_link_libraries(reyes_io PUBLIC reyes_frame PRIVATE OpenEXR::OpenEXR OpenEXR::OpenEXRCore Imath::Imath
                      nlohmann_json::nlohmann_json)
target_include_directories(reyes_io PRIVATE ${STB_INCLUDE_DIR})
reyes_host_flags(reyes_io)
# Displacement "heightmap" reads its OpenEXR map while parsing.
target_link_libraries(reyes_rib PRIVATE reyes_io)

# The multithreaded CPU Reyes pipeline: the ground truth.
set(REYES_CPU_SOURCES
    cpu/src/bucket_rows.cpp
    cpu/src/cpu_renderer.cpp
    cpu/src/dice_shade_stage.cpp
    cpu/src/filter_stage.cpp
    cpu/src/sample_stage.cpp
    cpu/src/split_stage.cpp)
add_library(reyes_cpu STATIC ${REYES_CPU_SOURCES})
target_include_directories(reyes_cpu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpu/include)
target_link_libraries(reyes_cpu PUBLIC reyes_frame PRIVATE TBB::tbb)
reyes_host_flags(reyes_cpu)
if(REYES_VERIFICATION_BUILD)
  target_compile_definitions(reyes_cpu PRIVATE REYES_HOST_STRICT_FP=1)
endif()
