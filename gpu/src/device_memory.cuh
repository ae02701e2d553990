// Device memory for frames: arrays that grow on overflow and are kept between frames, the
// per-process context (stream, events, capacities) and the DeviceFrame view of it
// (internal; frame_driver.cu is its user).
#pragma once

#include <algorithm>
#include <mutex>
#include <string>
#include <vector>

#include "device_frame.cuh"
#include "reyes/frame/resource_limits.h"
#include "split.cuh"

namespace reyes::gpu::detail {

// cudaMalloc on the current device under the limit set_device_memory_limit gave it. Over the
// limit, or when the device itself runs out, throws ResourceLimitExceeded saying how much was
// asked, how much reyes holds, what the device has free and what to change; nothing is
// allocated then, and the device stays usable (a DeviceMemoryRefused, so a frame can tell it
// from the other limits). device_free gives the bytes back.
struct DeviceMemoryRefused : ResourceLimitExceeded {
  using ResourceLimitExceeded::ResourceLimitExceeded;
};
void* device_malloc(size_t bytes);
void device_free(void* ptr, size_t bytes);
// The limit of reyes's arrays on the current device (0: only the device's own memory).
void set_device_memory_limit(uint64_t bytes);
uint64_t device_memory_limit();
uint64_t device_bytes_held();

template <typename T>
struct DeviceArray {
  T* ptr = nullptr;
  size_t count = 0;
  // Grows (never shrinks); contents are not kept. `zero` clears new memory.
  void reserve(size_t n, bool zero = false) {
    if (holds(n)) return;
    if (ptr) device_free(ptr, count * sizeof(T));
    ptr = nullptr;
    count = 0;
    size_t bytes = std::max<size_t>(n, 1) * sizeof(T);
    ptr = static_cast<T*>(device_malloc(bytes));
    count = std::max<size_t>(n, 1);
    if (zero) REYES_CUDA_CHECK(cudaMemset(ptr, 0, bytes));
  }
  void upload(const std::vector<T>& v, cudaStream_t s) {
    reserve(v.size());
    if (!v.empty())
      REYES_CUDA_CHECK(
          cudaMemcpyAsync(ptr, v.data(), v.size() * sizeof(T), cudaMemcpyHostToDevice, s));
  }
  // Whether it already has room for n elements (reserve(n) does nothing then).
  bool holds(size_t n) const { return ptr && n <= count; }
  size_t bytes() const { return ptr ? count * sizeof(T) : 0; }
  // What reserve(n) leaves the array holding.
  size_t bytes_after_reserve(size_t n) const {
    return holds(n) ? bytes() : std::max<size_t>(n, 1) * sizeof(T);
  }
  void release() {
    if (ptr) device_free(ptr, bytes());
    ptr = nullptr;
    count = 0;
  }
  void download(std::vector<T>& v, size_t n, cudaStream_t s) const {
    v.resize(n);
    if (n)
      REYES_CUDA_CHECK(cudaMemcpyAsync(v.data(), ptr, n * sizeof(T), cudaMemcpyDeviceToHost, s));
  }
};

struct Context {
  int device = -1;
  cudaStream_t stream = nullptr;
  uint32_t epoch = 0;
  Capacities cap;  // grown on overflow, remembered for later frames
  DeviceArray<BezierPatch<float>> patches;
  DeviceArray<PrimInfo> prims;
  DeviceArray<Material> materials;
  DeviceArray<PrimitiveVariables<float>> variables;
  DeviceArray<Light> lights;
  DeviceArray<Displacement> displacements;
  DeviceArray<float> texels;
  DeviceArray<float> filter_table;
  // Queue items are K motion keys wide (split_item_bytes, dice_item_bytes): raw bytes.
  DeviceArray<unsigned char> split_items, split_items_next, dice_items;
  DeviceArray<unsigned> split_ready, dice_ready, sample_ready, sample_items;
  DeviceArray<QueueState> q;
  DeviceArray<unsigned long long> counters;
  DeviceArray<LeafRecord> leaves;
  DeviceArray<GridRecord> grids;
  DeviceArray<float> P, N, u, v, Ci;
  DeviceArray<float> P_later;  // moving frames: K - 1 later keys x vertex capacity x 3
  DeviceArray<unsigned long long> keys;
  DeviceArray<float> color;
  DeviceArray<unsigned> winner_slot, winner_mp;
  DeviceArray<unsigned char> offsets;
  DeviceArray<int32_t> sample_xy;
  DeviceArray<unsigned long long> mp_table;  // resolve's hash table (cleared on the device)
  DeviceArray<uint2> collisions;
  DeviceArray<float> time_lens;               // moving frames: time_lens_count x 3
  DeviceArray<uint16_t> time_stratum_sample;  // moving frames: time_lens_count
  std::string pattern_key;  // resolution, sampler and seed the pattern was made for
  DeviceArray<float> image;
  int multiprocessors = 0;
  cudaEvent_t ev[8] = {};

  // Every DeviceArray above, as f(array): a new array is added here, beside its declaration, or
  // release_arrays would leave it allocated under a lower memory limit.
  template <typename F>
  void for_each_array(F&& f) {
    f(patches), f(prims), f(materials), f(variables), f(lights), f(displacements), f(texels),
        f(filter_table);
    f(split_items), f(split_items_next), f(dice_items);
    f(split_ready), f(dice_ready), f(sample_ready), f(sample_items);
    f(q), f(counters), f(leaves), f(grids), f(P), f(N), f(u), f(v), f(Ci), f(P_later);
    f(keys), f(color), f(winner_slot), f(winner_mp), f(offsets), f(sample_xy), f(mp_table);
    f(collisions), f(time_lens), f(time_stratum_sample), f(image);
  }
};

// Frees every array of the context (they grow again on the next frame): a memory limit lower
// than what earlier frames left allocated starts over under it. keep_image: all but the image
// (a frame part-filtered into it starts its next band over in shorter bands).
void release_arrays(Context& c, bool keep_image = false);

// The process's context for `device` (created on first use; callers hold context_mutex()).
Context& context(int device);
std::mutex& context_mutex();

// Grows the context's arrays to `cap` and the frame's sample buffer and image.
void allocate(Context& c, const Capacities& cap, const FrameParams& p, uint32_t sample_count,
              size_t pixels);
// The bytes reyes would hold on the device after allocate(c, cap, p, sample_count, pixels):
// what it holds now (the scene included), with each frame array at the size allocate leaves.
uint64_t frame_bytes(Context& c, const Capacities& cap, const FrameParams& p, uint32_t sample_count,
                     size_t pixels);

DeviceFrame device_frame(Context& c, const FrameParams& p, uint32_t prim_count,
                         uint32_t sample_count);

}  // namespace reyes::gpu::detail
