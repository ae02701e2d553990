// The kernel-per-stage baseline (Patney and Owens style, what the paper improves on): one
// launch per split level, breadth first over a level array, with the level's size read back
// by the host between launches; then one launch dicing and shading every leaf; then one
// launch sampling every grid. Same procedures as the megakernel, so the same image.
#include <utility>

#include "dice_shade.cuh"
#include "kernels.cuh"
#include "sample.cuh"
#include "split.cuh"

namespace reyes::gpu::detail {

namespace {

constexpr int kThreads = 256;

template <int K>
__global__ void seed_roots(DeviceFrame f) {
  const unsigned p = blockIdx.x * blockDim.x + threadIdx.x;
  if (p < f.prim_count) static_cast<PatchItem<float, K>*>(f.split_items)[p] = root_item<K>(f, p);
}

// One split level: a thread per item. The loop runs whole warps so the warp helpers see
// every lane. The level's size is read on the device (the previous level's count, or
// `first_count` for the roots), so the host enqueues several levels per round trip; a level
// after an overflow, or past the last, does nothing.
template <int K>
__global__ void __launch_bounds__(kThreads)
    split_level(DeviceFrame f, const PatchItem<float, K>* in, const unsigned* in_count_at,
                unsigned first_count, PatchItem<float, K>* out, unsigned* out_count) {
  if (__shfl_sync(~0u, lane_id() == 0 && overflowed(f), 0)) return;
  const unsigned in_count =
      in_count_at ? min(load_relaxed(in_count_at), f.cap.split_items) : first_count;
  if (in_count > 0 && blockIdx.x == 0 && threadIdx.x == 0) atomicAdd(&f.q->split_levels, 1u);
  const unsigned stride = gridDim.x * blockDim.x;
  for (unsigned base = blockIdx.x * blockDim.x; base < in_count; base += stride) {
    const unsigned idx = base + threadIdx.x;
    const bool active = idx < in_count;
    SplitOutcome o;
    clear_outcome(o);
    unsigned depth = 0;
    PatchItem<float, K> item;
    if (active) {
      item = in[idx];
      depth = item.depth;
      bound_split_item(f, item, o);
    }
    count_split_batch(f, active, o, depth);
    unsigned total_children, total_dice;
    unsigned child_off = warp_exclusive_scan(unsigned(o.children), total_children);
    unsigned dice_off = warp_exclusive_scan(o.dice ? 1u : 0u, total_dice);
    unsigned child_base = 0, dice_base = 0;
    if (lane_id() == 0) {
      if (total_children) child_base = atomicAdd(out_count, total_children);
      if (total_dice) dice_base = atomicAdd(&f.q->tail[kDiceQueue], total_dice);
    }
    child_base = __shfl_sync(~0u, child_base, 0);
    dice_base = __shfl_sync(~0u, dice_base, 0);
    if (o.children) {
      const unsigned s0 = child_base + child_off, s1 = s0 + 1;
      const bool ok0 = s0 < f.cap.split_items, ok1 = s1 < f.cap.split_items;
      if (!ok0 || !ok1) set_overflow(f, kOverflowSplit);
      emit_children<K>(item, o, f.params.split, ok0 ? out + s0 : nullptr, ok1 ? out + s1 : nullptr);
    }
    if (o.dice) {
      unsigned slot = dice_base + dice_off;
      if (slot >= f.cap.dice_items)
        set_overflow(f, kOverflowDice);
      else
        emit_dice<K>(item, o, static_cast<DiceItem<K>*>(f.dice_items) + slot);
    }
  }
}

// Dice + Shade: a warp per leaf. The kernels read their item counts on the device, so the host
// launches them without waiting to read the counts back (each round trip idled the GPU).
template <int K, bool Moving>
__global__ void __launch_bounds__(kThreads) dice_all(DeviceFrame f) {
  const unsigned count = min(load_relaxed(&f.q->tail[kDiceQueue]), f.cap.dice_items);
  const unsigned warps = gridDim.x * blockDim.x / 32;
  const auto* items = static_cast<const DiceItem<K>*>(f.dice_items);
  for (unsigned w = (blockIdx.x * blockDim.x + threadIdx.x) / 32; w < count; w += warps)
    dice_shade_grid<K, Moving>(f, items[w]);
}

// Sample: a warp per grid, one kernel per sampling loop. Two blocks per SM (at most 128
// registers): left to itself ptxas gives the moving loops 160-210 registers and one block, and
// the coherent mbdof teapot's sample stage took 8.0 ms instead of 5.4 (H200, 1080p x 16).
template <int K, bool Moving, bool ByPlacement>
__global__ void __launch_bounds__(kThreads, 2) sample_all(DeviceFrame f) {
  const unsigned count = min(load_relaxed(&f.q->grid_count), f.cap.grids);
  // A warp takes the next grid when it is done with one, rather than every warps-th grid: the
  // grids' costs differ by orders of magnitude (a defocused grid's search region under the
  // random strategy), and with a fixed share the SMs idled a third of the kernel's time while
  // the last warps finished (ncu, H100, the random mbdof teapot).
  for (;;) {
    unsigned w = 0;
    if (lane_id() == 0) w = atomicAdd(&f.q->sample_next, 1u);
    w = __shfl_sync(~0u, w, 0);
    if (w >= count) break;
    const GridRecord g = f.grids[w];
    if (g.culled) continue;
    if constexpr (ByPlacement)
      sample_moving_grid_placed<K>(f, g);
    else if constexpr (Moving)
      sample_moving_grid_random<K>(f, g);
    else
      sample_static_grid(f, g);
  }
}

int blocks_for(const void* kernel, int device) {
  int per_sm = 0, sms = 0;
  REYES_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, kernel, kThreads, 0));
  REYES_CUDA_CHECK(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device));
  return per_sm * sms;
}

template <int K, bool Moving, bool ByPlacement>
void launch_sample_all(const DeviceFrame& f, int device, cudaStream_t stream) {
  if constexpr (ByPlacement && !Moving) {
    return;  // a static frame has no placements
  } else {
    const auto kernel = sample_all<K, Moving, ByPlacement>;
    kernel<<<blocks_for(reinterpret_cast<const void*>(kernel), device), kThreads, 0, stream>>>(f);
    REYES_CUDA_CHECK(cudaGetLastError());
  }
}

template <int K, bool Moving>
int run_multipass_keyed(const DeviceFrame& f, int device, cudaStream_t stream, float* split_ms,
                        float* dice_ms, float* sample_ms) {
  cudaEvent_t e0, e1, e2, e3;
  REYES_CUDA_CHECK(cudaEventCreate(&e0));
  REYES_CUDA_CHECK(cudaEventCreate(&e1));
  REYES_CUDA_CHECK(cudaEventCreate(&e2));
  REYES_CUDA_CHECK(cudaEventCreate(&e3));
  REYES_CUDA_CHECK(cudaEventRecord(e0, stream));
  seed_roots<K><<<(f.prim_count + kThreads - 1) / kThreads, kThreads, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
  const int split_blocks = blocks_for(reinterpret_cast<const void*>(split_level<K>), device);
  auto* in = static_cast<PatchItem<float, K>*>(f.split_items);
  auto* out = static_cast<PatchItem<float, K>*>(f.split_items_next);
  // Levels are enqueued kLevelsPerRoundTrip at a time; then one round trip reads the last one's
  // size, the levels that had items and the overflow flags (each round trip idles the GPU).
  constexpr int kLevelsPerRoundTrip = 4;
  unsigned count = f.prim_count, levels = 0;
  unsigned long long overflow = 0;
  for (int level = 0; count > 0;) {
    for (int k = 0; k < kLevelsPerRoundTrip; ++k, ++level) {
      unsigned* next = &f.q->level_count[level & 1];
      REYES_CUDA_CHECK(cudaMemsetAsync(next, 0, sizeof(unsigned), stream));
      const unsigned* in_count = level == 0 ? nullptr : &f.q->level_count[(level - 1) & 1];
      const unsigned want = (f.prim_count + kThreads - 1) / kThreads;
      const unsigned blocks =
          level == 0 && want < unsigned(split_blocks) ? want : unsigned(split_blocks);
      split_level<K><<<blocks, kThreads, 0, stream>>>(f, in, in_count, f.prim_count, out, next);
      REYES_CUDA_CHECK(cudaGetLastError());
      std::swap(in, out);
    }
    REYES_CUDA_CHECK(cudaMemcpyAsync(&count, &f.q->level_count[(level - 1) & 1], sizeof(count),
                                     cudaMemcpyDeviceToHost, stream));
    REYES_CUDA_CHECK(cudaMemcpyAsync(&levels, &f.q->split_levels, sizeof(levels),
                                     cudaMemcpyDeviceToHost, stream));
    REYES_CUDA_CHECK(cudaMemcpyAsync(&overflow, &f.counters[kOverflow], sizeof(overflow),
                                     cudaMemcpyDeviceToHost, stream));
    REYES_CUDA_CHECK(cudaStreamSynchronize(stream));
    if (overflow) break;
    if (count > f.cap.split_items) break;  // flagged already
  }
  REYES_CUDA_CHECK(cudaEventRecord(e1, stream));
  if (!overflow) {
    const int dice_blocks = blocks_for(reinterpret_cast<const void*>(dice_all<K, Moving>), device);
    dice_all<K, Moving><<<dice_blocks, kThreads, 0, stream>>>(f);
    REYES_CUDA_CHECK(cudaGetLastError());
    REYES_CUDA_CHECK(cudaEventRecord(e2, stream));
    if (Moving && samples_by_placement(f.params))
      launch_sample_all<K, Moving, true>(f, device, stream);
    else
      launch_sample_all<K, Moving, false>(f, device, stream);
  } else {
    REYES_CUDA_CHECK(cudaEventRecord(e2, stream));
  }
  REYES_CUDA_CHECK(cudaEventRecord(e3, stream));
  REYES_CUDA_CHECK(cudaEventSynchronize(e3));
  REYES_CUDA_CHECK(cudaEventElapsedTime(split_ms, e0, e1));
  REYES_CUDA_CHECK(cudaEventElapsedTime(dice_ms, e1, e2));
  REYES_CUDA_CHECK(cudaEventElapsedTime(sample_ms, e2, e3));
  for (cudaEvent_t e : {e0, e1, e2, e3}) cudaEventDestroy(e);
  return int(levels);
}

}  // namespace

int run_multipass(const DeviceFrame& f, int device, cudaStream_t stream, float* split_ms,
                  float* dice_ms, float* sample_ms) {
  if (!f.params.moving)
    return run_multipass_keyed<1, false>(f, device, stream, split_ms, dice_ms, sample_ms);
  switch (f.params.motion_slots) {
    case 1:
      return run_multipass_keyed<1, true>(f, device, stream, split_ms, dice_ms, sample_ms);
    case 2:
      return run_multipass_keyed<2, true>(f, device, stream, split_ms, dice_ms, sample_ms);
    default:
      return run_multipass_keyed<4, true>(f, device, stream, split_ms, dice_ms, sample_ms);
  }
}

}  // namespace reyes::gpu::detail
