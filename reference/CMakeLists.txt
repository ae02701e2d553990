# Shared math headers (host and device), scene description and the CPU reference renderer.
add_library(reyes_core INTERFACE)
target_include_directories(reyes_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(reyes_core INTERFACE cxx_std_17)

# RIB parser: text -> reyes::Scene (host only; uses GLM for transforms).
file(GLOB REYES_RIB_SOURCES CONFIGURE_DEPENDS src/rib/*.cpp)
add_library(reyes_rib STATIC ${REYES_RIB_SOURCES})
target_link_libraries(reyes_rib PUBLIC reyes_core)
target_include_directories(reyes_rib PRIVATE ${GLM_INCLUDE_DIR})
reyes_host_flags(reyes_rib)

# Images (EXR through OpenEXR, PNG previews through stb) and per-stage dumps.
file(GLOB REYES_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
add_library(reyes_io STATIC ${REYES_IO_SOURCES})
target_link_libraries(reyes_io PUBLIC reyes_core PRIVATE OpenEXR::OpenEXR Imath::Imath
                      nlohmann_json::nlohmann_json)
target_include_directories(reyes_io PRIVATE ${STB_INCLUDE_DIR})
reyes_host_flags(reyes_io)

# The multithreaded CPU Reyes pipeline: the ground truth.
file(GLOB REYES_REFERENCE_SOURCES CONFIGURE_DEPENDS src/pipeline/*.cpp)
add_library(reyes_reference STATIC ${REYES_REFERENCE_SOURCES})
target_link_libraries(reyes_reference PUBLIC reyes_core reyes_io TBB::tbb)
reyes_host_flags(reyes_reference)
