# The CUDA megakernel renderer (docs/architecture.md, docs/gpu.md). Built for CMAKE_CUDA_ARCHITECTURES
# (default 90: H100/H200); compiles wherever nvcc is present (CI has no GPU: the tests skip).
# It links the shared layer (reyes_frame: core math, scene model, frame setup) and never the
# CPU pipeline or oneTBB (tests/unit/architecture_test.cpp checks the link line).
set(REYES_GPU_SOURCES
    src/device_memory.cu
    src/filter.cu
    src/frame_driver.cu
    src/megakernel.cu
    src/multipass.cu
    src/resolve.cu
    src/sample_buffer.cu
    src/gpu_renderer.cpp)
add_library(reyes_gpu STATIC ${REYES_GPU_SOURCES})
target_include_directories(reyes_gpu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(reyes_gpu PUBLIC reyes_frame)
set_target_properties(reyes_gpu PROPERTIES CUDA_SEPARABLE_COMPILATION OFF
                      CUDA_RUNTIME_LIBRARY Static POSITION_INDEPENDENT_CODE ON)
# The probe names the architectures when a device cannot run this build.
string(REPLACE ";" " " _reyes_cuda_archs "${CMAKE_CUDA_ARCHITECTURES}")
target_compile_definitions(reyes_gpu PRIVATE REYES_CUDA_ARCHITECTURES="${_reyes_cuda_archs}")
target_compile_options(reyes_gpu PRIVATE
  $<$<COMPILE_LANGUAGE:CUDA>:-lineinfo
    --expt-relaxed-constexpr -Xcompiler=-Wall>)
if(REYES_VERIFICATION_BUILD)
  # Strict IEEE on the device too, so the GPU's splits, grids and coverage equal the host's.
  target_compile_options(reyes_gpu PRIVATE
    $<$<COMPILE_LANGUAGE:CUDA>:--fmad=false --prec-div=true --prec-sqrt=true>)
  target_compile_definitions(reyes_gpu PUBLIC REYES_GPU_VERIFICATION_BUILD=1)
endif()
find_package(CUDAToolkit REQUIRED)
target_link_libraries(reyes_gpu PRIVATE CUDA::cudart_static)
reyes_host_flags(reyes_gpu)
