// One qualifier for code that both the host compiler and nvcc build (pbrt-v4 style).
// Shared headers never include CUDA headers: under nvcc the qualifier expands to
// __host__ __device__, elsewhere to nothing.
#pragma once

#if defined(__CUDACC__)
#define REYES_HD __host__ __device__
#define REYES_INLINE __forceinline__
#else
#define REYES_HD
#define REYES_INLINE inline
#endif

#define REYES_HDI REYES_HD REYES_INLINE

// A shared function the device compiles as one body, called, never inlined. nvcc contracts
// a * b + c into a fused multiply-add after inlining, so the same function inlined into two
// kernels (the megakernel and the multipass stage kernel) may round differently in each; called,
// it is the same instructions for every caller. For functions whose result the two schedules
// must agree on but the host oracle does not recompute bit for bit in the production build.
#if defined(__CUDACC__)
#define REYES_HD_CALLED __host__ __device__ __noinline__
#else
#define REYES_HD_CALLED
#endif

// A load through the read-only data cache on the device (tables every thread reads), a plain
// load on the host.
template <typename T>
REYES_HDI T load_readonly(const T* p) {
#if defined(__CUDA_ARCH__)
  return __ldg(p);
#else
  return *p;
#endif
}
