// Device-side view of one frame: the uploaded scene, the work queues, the grid pool, the
// sample buffer and the counters. Passed by value to every kernel. Also: error checking and
// the small warp and memory-ordering helpers the procedures share.
#pragma once

#include <cuda_runtime.h>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "frame.h"

namespace reyes::gpu::detail {

#define REYES_CUDA_CHECK(expr)                                                              \
  do {                                                                                      \
    cudaError_t _e = (expr);                                                                \
    if (_e != cudaSuccess)                                                                  \
      throw std::runtime_error(std::string("CUDA error: ") + cudaGetErrorString(_e) + " (" + \
                               #expr + ", " __FILE__ ":" + std::to_string(__LINE__) + ")");  \
  } while (0)

// A leaf to dice: its control points, the leaf record it belongs to and its dice rate.
struct DiceItem {
  PatchItem<float> item;
  uint32_t leaf_index;
  uint16_t nu, nv;
};

// Queue heads and tails (append-only arrays, one frame's worth).
enum QueueIndex : int { kSplitQueue = 0, kDiceQueue = 1, kSampleQueue = 2 };
struct QueueState {
  unsigned int head[3];
  unsigned int tail[3];
  int outstanding;        // items pushed and not yet fully processed (all queues)
  unsigned int leaf_count, grid_count, vertex_count;
  unsigned int level_count[2];  // multipass: items in the current / next level
  unsigned int collision_count;  // resolve: pairs appended to DeviceFrame::collisions
};

enum OverflowBit : unsigned {
  kOverflowSplit = 1u,
  kOverflowDice = 2u,
  kOverflowSample = 4u,
  kOverflowGrids = 8u,
  kOverflowVertices = 16u,
  kOverflowLeaves = 32u,
  kOverflowCollisions = 64u,
};

struct DeviceFrame {
  FrameParams params;
  const BezierPatch<float>* patches;
  const PrimInfo* prims;
  const Material* materials;
  const Light* lights;
  const float* filter_table;
  uint32_t prim_count;
  uint32_t epoch;  // ready flags hold the epoch of the frame that wrote the slot
  Capacities cap;
  // Queues (the multipass schedule uses split_items as two level arrays of cap.split_items).
  PatchItem<float>* split_items;
  PatchItem<float>* split_items_next;
  unsigned int* split_ready;
  DiceItem* dice_items;
  unsigned int* dice_ready;
  unsigned int* sample_items;
  unsigned int* sample_ready;
  QueueState* q;
  unsigned long long* counters;  // kCounterCount
  // Outputs.
  LeafRecord* leaves;
  GridRecord* grids;
  float* P;   // 3 per vertex
  float* N;   // 3 per vertex
  float* u;
  float* v;
  float* Ci;  // 3 per vertex
  unsigned long long* keys;  // width * height * spp
  float* color;              // 3 per sample
  unsigned int* winner_slot;
  unsigned int* winner_mp;
  unsigned char* offsets;    // 2 per sample: sample position inside its pixel, 1/256 px
  // Resolve: open-addressing hash table micropolygon id -> (pool slot << 8 | mp), sized on the
  // device from the frame's micropolygon count (a power of two <= mp_table_cap), and the list of
  // (id, payload) pairs for ids that more than one micropolygon has.
  unsigned long long* mp_table;
  uint32_t mp_table_cap;  // entries allocated (a power of two)
  uint2* collisions;
  float* image;
  uint32_t sample_count;
};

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

__device__ __forceinline__ void set_overflow(const DeviceFrame& f, unsigned bit) {
  atomicOr(&f.counters[kOverflow], (unsigned long long)bit);
}
__device__ __forceinline__ bool overflowed(const DeviceFrame& f) {
  return load_relaxed(&f.counters[kOverflow]) != 0;
}

// ---- warp helpers (every lane of the warp must call them) ---------------------------------

__device__ __forceinline__ int lane_id() { return int(threadIdx.x & 31u); }

__device__ __forceinline__ unsigned warp_sum(unsigned v) { return __reduce_add_sync(~0u, v); }
__device__ __forceinline__ unsigned warp_max(unsigned v) { return __reduce_max_sync(~0u, v); }

// Adds each lane's value to a counter with one atomic per warp.
__device__ __forceinline__ void warp_count(const DeviceFrame& f, int counter, unsigned v) {
  unsigned s = warp_sum(v);
  if (lane_id() == 0 && s) atomicAdd(&f.counters[counter], (unsigned long long)s);
}
__device__ __forceinline__ void warp_count_max(const DeviceFrame& f, int counter, unsigned v) {
  unsigned m = warp_max(v);
  if (lane_id() == 0) atomicMax(&f.counters[counter], (unsigned long long)m);
}

// Exclusive prefix sum over the warp; `total` gets the sum.
__device__ __forceinline__ unsigned warp_exclusive_scan(unsigned v, unsigned& total) {
  unsigned x = v;
  for (int d = 1; d < 32; d <<= 1) {
    unsigned y = __shfl_up_sync(~0u, x, d);
    if (lane_id() >= d) x += y;
  }
  total = __shfl_sync(~0u, x, 31);
  return x - v;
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
