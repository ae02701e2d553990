cmake_minimum_required(VERSION 3.25)
project(reyes VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(REYES_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(REYES_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang; see scripts/fuzz)" OFF)
option(REYES_VERIFICATION_BUILD
       "Strict IEEE arithmetic on host and device (no FMA contraction) so stage outputs compare in ULPs"
       OFF)

# CUDA is used when nvcc is there; the CPU side never needs it.
include(CheckLanguage)
check_language(CUDA)
if(CMAKE_CUDA_COMPILER)
  set(_reyes_cuda_default ON)
else()
  set(_reyes_cuda_default OFF)
endif()
option(REYES_ENABLE_CUDA "Build the CUDA megakernel renderer (gpu/)" ${_reyes_cuda_default})
if(REYES_ENABLE_CUDA)
  # Hopper (H100/H200) unless the user asks for others, e.g. -DCMAKE_CUDA_ARCHITECTURES=90-real.
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    set(CMAKE_CUDA_ARCHITECTURES 90)
  endif()
  enable_language(CUDA)
  set(CMAKE_CUDA_STANDARD 17)
  set(CMAKE_CUDA_STANDARD_REQUIRED ON)
endif()

set(REYES_WARNING_FLAGS -Wall -Wextra)
if(REYES_WERROR)
  list(APPEND REYES_WARNING_FLAGS -Werror)
endif()
set(REYES_FP_FLAGS)
if(REYES_VERIFICATION_BUILD)
  set(REYES_FP_FLAGS -ffp-contract=off)
endif()

find_package(TBB REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(Imath 3 REQUIRED)
find_package(embree 3 REQUIRED)
# OpenSubdiv (Debian libosd-dev): its CMake package names static libraries that Debian does not
# ship, so find_package(OpenSubdiv) fails; the shared CPU library and headers are found directly.
find_path(OSD_INCLUDE_DIR opensubdiv/bfr/surface.h REQUIRED)
find_library(OSD_CPU_LIBRARY osdCPU REQUIRED)
add_library(OpenSubdiv::osdCPU UNKNOWN IMPORTED)
set_target_properties(OpenSubdiv::osdCPU PROPERTIES IMPORTED_LOCATION "${OSD_CPU_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${OSD_INCLUDE_DIR}")
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)

# Applies the project's warning and floating-point flags to a host C++ target.
function(reyes_host_flags target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${REYES_WARNING_FLAGS} ${REYES_FP_FLAGS}>)
endfunction()

add_subdirectory(reference)
if(REYES_ENABLE_CUDA)
  add_subdirectory(gpu)
endif()
add_subdirectory(compare)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# The layer boundaries as data for tests/unit/architecture_test.cpp: each target's direct link
# dependencies (build and interface), written at generate time.
set(REYES_LAYER_TARGETS reyes_core reyes_scene reyes_rib reyes_frame reyes_io reyes_cpu
    reyes_compare reyes_backend reyes_cli reyes_gpu)
foreach(t ${REYES_LAYER_TARGETS})
  if(TARGET ${t})
    get_target_property(_type ${t} TYPE)
    if(_type STREQUAL "INTERFACE_LIBRARY")
      set(_links "")
    else()
      set(_links "$<TARGET_PROPERTY:${t},LINK_LIBRARIES>")
    endif()
    file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/architecture/${t}.links
         CONTENT "${_links};$<TARGET_PROPERTY:${t},INTERFACE_LINK_LIBRARIES>\n")
  endif()
endforeach()
