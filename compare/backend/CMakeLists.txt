# The backend contract: one render entry point over the CPU reference and (when built) the GPU
# renderer, with the check that a backend honours every setting it is given.
add_library(reyes_backend STATIC src/render.cpp)
target_include_directories(reyes_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(reyes_backend PUBLIC reyes_frame PRIVATE reyes_cpu)
if(TARGET reyes_gpu)
  target_link_libraries(reyes_backend PRIVATE reyes_gpu)
  target_compile_definitions(reyes_backend PRIVATE REYES_HAVE_GPU=1)
endif()
reyes_host_flags(reyes_backend)
