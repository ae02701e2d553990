// Device-side view of one frame: the uploaded scene, the work queues, the grid pool, the
// sample buffer and the counters. Passed by value to every kernel. Also: CUDA error checking,
// the overflow flag and the warp-aggregated counters.
#pragma once

#include <cuda_runtime.h>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "device_interface.h"
#include "device_sync.cuh"
#include "reyes/frame/device_fault.h"

namespace reyes::gpu::detail {

// Any CUDA error is a DeviceFault (reyes/frame/device_fault.h): the frame is lost, never
// returned in part. Device memory that runs out is refused earlier, in device_malloc.
#define REYES_CUDA_CHECK(expr)                                                                \
  do {                                                                                        \
    cudaError_t _e = (expr);                                                                  \
    if (_e != cudaSuccess)                                                                    \
      throw ::reyes::DeviceFault(std::string("GPU fault: ") + cudaGetErrorString(_e) + " (" + \
                                 #expr + ", " __FILE__ ":" + std::to_string(__LINE__) + ")"); \
  } while (0)

// Queue heads and tails (append-only arrays, one frame's worth).
enum QueueIndex : int { kSplitQueue = 0, kDiceQueue = 1, kSampleQueue = 2 };
struct QueueState {
  unsigned int head[3];
  unsigned int tail[3];
  int outstanding;  // items pushed and not yet fully processed (all queues)
  unsigned int leaf_count, grid_count, vertex_count;
  unsigned int level_count[2];   // multipass: items in the current / next level
  unsigned int split_levels;     // multipass: levels that had items
  unsigned int collision_count;  // resolve: pairs appended to DeviceFrame::collisions
  unsigned int sample_next;      // multipass: the next grid a sample warp takes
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
  const PrimitiveVariables<float>* variables;  // per primitive that has them (PrimInfo)
  const Light* lights;
  const Displacement* displacements;
  const float* texels;  // height maps
  const float* filter_table;
  uint32_t prim_count;
  uint32_t epoch;  // ready flags hold the epoch of the frame that wrote the slot
  Capacities cap;
  // Queues (the multipass schedule uses split_items as two level arrays of cap.split_items).
  // Queue items of the frame's key count K (PatchItem<float, K>, DiceItem<K>): typed by the
  // kernels instantiated for K (split.cuh).
  void* split_items;
  void* split_items_next;
  unsigned int* split_ready;
  void* dice_items;
  unsigned int* dice_ready;
  unsigned int* sample_items;
  unsigned int* sample_ready;
  QueueState* q;
  unsigned long long* counters;  // kCounterCount
  // Outputs.
  LeafRecord* leaves;
  GridRecord* grids;
  float* P;        // 3 per vertex: the position at the first motion key (shutter open)
  float* P_later;  // keys 1..K-1 of moving frames, key-major: ((k - 1) * cap.vertices + v) * 3
  float* N;        // 3 per vertex
  float* u;
  float* v;
  float* Ci;                 // 3 per vertex
  unsigned long long* keys;  // width * height * spp
  float* color;              // 3 per sample
  unsigned int* winner_slot;
  unsigned int* winner_mp;
  unsigned char* offsets;  // 2 per sample: sample position inside its pixel, 1/256 px
  // Resolve: open-addressing hash table micropolygon id -> (pool slot << 8 | mp), sized on the
  // device from the frame's micropolygon count (a power of two <= mp_table_cap), and the list of
  // (id, payload) pairs for ids that more than one micropolygon has.
  unsigned long long* mp_table;
  uint32_t mp_table_cap;  // entries allocated (a power of two)
  uint2* collisions;
  float* image;
  uint32_t sample_count;
  int multiprocessors;  // of the device the frame runs on (queried, not assumed)
};

__device__ __forceinline__ void set_overflow(const DeviceFrame& f, unsigned bit) {
  atomicOr(&f.counters[kOverflow], (unsigned long long)bit);
}
__device__ __forceinline__ bool overflowed(const DeviceFrame& f) {
  return load_relaxed(&f.counters[kOverflow]) != 0;
}

// Adds each lane's value to a counter with one atomic per warp.
__device__ __forceinline__ void warp_count(const DeviceFrame& f, int counter, unsigned v) {
  unsigned s = warp_sum(v);
  if (lane_id() == 0 && s) atomicAdd(&f.counters[counter], (unsigned long long)s);
}
__device__ __forceinline__ void warp_count_max(const DeviceFrame& f, int counter, unsigned v) {
  unsigned m = warp_max(v);
  if (lane_id() == 0) atomicMax(&f.counters[counter], (unsigned long long)m);
}

}  // namespace reyes::gpu::detail
