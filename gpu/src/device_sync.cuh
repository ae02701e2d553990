// Device-side synchronisation helpers every procedure uses: memory-ordered loads and stores
// between SMs, warp reductions and scans, and word-wise record loads.
#pragma once

#include <cuda_runtime.h>

namespace reyes::gpu::detail {

// ---- memory ordering --------------------------------------------------------------------

__device__ __forceinline__ unsigned int load_acquire(const unsigned int* p) {
  unsigned int v;
  asm volatile("ld.acquire.gpu.global.u32 %0, [%1];" : "=r"(v) : "l"(p) : "memory");
  return v;
}
__device__ __forceinline__ void store_release(unsigned int* p, unsigned int v) {
  asm volatile("st.release.gpu.global.u32 [%0], %1;" ::"l"(p), "r"(v) : "memory");
}
__device__ __forceinline__ int load_relaxed(const int* p) {
  int v;
  asm volatile("ld.relaxed.gpu.global.s32 %0, [%1];" : "=r"(v) : "l"(p) : "memory");
  return v;
}
__device__ __forceinline__ unsigned int load_relaxed(const unsigned int* p) {
  unsigned int v;
  asm volatile("ld.relaxed.gpu.global.u32 %0, [%1];" : "=r"(v) : "l"(p) : "memory");
  return v;
}
__device__ __forceinline__ unsigned long long load_relaxed(const unsigned long long* p) {
  unsigned long long v;
  asm volatile("ld.relaxed.gpu.global.u64 %0, [%1];" : "=l"(v) : "l"(p) : "memory");
  return v;
}

// ---- warp helpers (every lane of the warp must call them) ---------------------------------

__device__ __forceinline__ int lane_id() {
  return int(threadIdx.x & 31u);
}

__device__ __forceinline__ unsigned warp_sum(unsigned v) {
  return __reduce_add_sync(~0u, v);
}
__device__ __forceinline__ unsigned warp_max(unsigned v) {
  return __reduce_max_sync(~0u, v);
}

// Exclusive prefix sum over the warp; `total` gets the sum (unsigned, or unsigned long long
// for sums of 32 counts that may pass 2^32).
template <typename T>
__device__ __forceinline__ T warp_exclusive_scan(T v, T& total) {
  T x = v;
  for (int d = 1; d < 32; d <<= 1) {
    const T y = __shfl_up_sync(~0u, x, d);
    if (lane_id() >= d) x += y;
  }
  total = __shfl_sync(~0u, x, 31);
  return x - v;
}

// Which lane's share holds item t of a warp's items shared out by warp_exclusive_scan: the first
// lane whose `end` (its exclusive start plus its count) passes t; a binary search of 5 shuffles.
template <typename T>
__device__ __forceinline__ int warp_owner(T end, T t) {
  int owner = 0;
  for (int step = 16; step >= 1; step >>= 1)
    if (__shfl_sync(~0u, end, owner + step - 1) <= t) owner += step;
  return owner < 31 ? owner : 31;
}

// Copies a record word by word from memory another SM wrote (after an acquire on its flag).
template <typename T>
__device__ __forceinline__ T load_record(const T* p) {
  static_assert(sizeof(T) % 4 == 0, "records are whole words");
  T out;
  const unsigned int* src = reinterpret_cast<const unsigned int*>(p);
  unsigned int* dst = reinterpret_cast<unsigned int*>(&out);
#pragma unroll
  for (int i = 0; i < int(sizeof(T) / 4); ++i) dst[i] = __ldcg(src + i);
  return out;
}

}  // namespace reyes::gpu::detail
