// The persistent megakernel (Whippletree style): every warp loops, taking work from the
// queue of the latest stage that has some (Sample > Dice+Shade > Bound+Split), running that
// procedure and pushing what it produces. Termination: an outstanding-work counter, raised by
// every push before the producing item lowers it, so it reaches zero exactly when all work
// is done. Overflow: a push past a queue's capacity sets a flag; all workers leave and the
// host reruns the frame with larger queues.
#include "dice_shade.cuh"
#include "kernels.cuh"
#include "sample.cuh"
#include "split.cuh"

namespace reyes::gpu::detail {

namespace {

constexpr int kWarpsPerBlock = 4;
constexpr int kBlockThreads = kWarpsPerBlock * 32;

// Waits until slot `idx` of a queue has been written (its flag holds this frame's epoch).
__device__ __forceinline__ bool wait_ready(const DeviceFrame& f, const unsigned int* ready,
                                           unsigned idx) {
  unsigned spins = 0;
  while (load_acquire(ready + idx) != f.epoch) {
    if ((++spins & 63u) == 0 && overflowed(f)) return false;
    __nanosleep(32);
  }
  return true;
}

// Lane 0 claims up to `want` items of queue `qi`; returns the first index, `n` the count.
__device__ __forceinline__ unsigned claim(const DeviceFrame& f, int qi, unsigned capacity,
                                          unsigned want, unsigned& n) {
  unsigned first = 0;
  n = 0;
  if (lane_id() == 0) {
    // Back off after a lost race: a thousand warps retrying one CAS at once serialize on it
    // (measured: 6.7 ms of megakernel for 0.9 ms of work without the backoff, docs/gpu.md).
    unsigned backoff = 32;
    for (;;) {
      unsigned h = load_relaxed(&f.q->head[qi]);
      unsigned t = load_relaxed(&f.q->tail[qi]);
      t = t < capacity ? t : capacity;
      if (h >= t) break;
      unsigned take = t - h < want ? t - h : want;
      if (atomicCAS(&f.q->head[qi], h, h + take) == h) {
        first = h;
        n = take;
        break;
      }
      __nanosleep(backoff);
      backoff = backoff < 1024 ? backoff * 2 : 1024;
    }
  }
  n = __shfl_sync(~0u, n, 0);
  first = __shfl_sync(~0u, first, 0);
  return first;
}

// Reserves `total` slots of queue `qi` (lane 0) and accounts for the new work; returns the base
// index. The high-water mark is the most items that were waiting at once.
__device__ __forceinline__ unsigned reserve(const DeviceFrame& f, int qi, unsigned total,
                                            int high_water_counter, int pushed_counter) {
  unsigned base = 0;
  if (lane_id() == 0 && total) {
    atomicAdd(&f.q->outstanding, int(total));
    base = atomicAdd(&f.q->tail[qi], total);
    unsigned head = load_relaxed(&f.q->head[qi]);
    unsigned waiting = base + total > head ? base + total - head : 0u;
    atomicMax(&f.counters[high_water_counter], (unsigned long long)waiting);
    atomicAdd(&f.counters[pushed_counter], (unsigned long long)total);
  }
  return __shfl_sync(~0u, base, 0);
}

__device__ __forceinline__ void finish(const DeviceFrame& f, unsigned items) {
  __syncwarp();
  if (lane_id() == 0 && items) {
    __threadfence();  // the items' pushes are visible before the count drops
    atomicSub(&f.q->outstanding, int(items));
  }
}

// One warp of Bound+Split: up to 32 patch items, a thread each.
template <int K>
__device__ void split_step(const DeviceFrame& f, unsigned first, unsigned n) {
  auto* items = static_cast<PatchItem<float, K>*>(f.split_items);
  const int lane = lane_id();
  const bool active = unsigned(lane) < n;
  SplitOutcome o;
  clear_outcome(o);
  unsigned depth = 0;
  PatchItem<float, K> item;
  if (active) {
    const unsigned idx = first + unsigned(lane);
    if (wait_ready(f, f.split_ready, idx)) {
      item = load_record(items + idx);
      depth = item.depth;
      bound_split_item(f, item, o);
    }
  }
  count_split_batch(f, active, o, depth);
  warp_count(f, kSplitPopped, active ? 1u : 0u);

  // Children back into the split queue, leaves to dice into the dice queue.
  unsigned total_children, total_dice;
  unsigned child_off = warp_exclusive_scan(unsigned(o.children), total_children);
  unsigned dice_off = warp_exclusive_scan(o.dice ? 1u : 0u, total_dice);
  unsigned child_base = reserve(f, kSplitQueue, total_children, kSplitHighWater, kSplitPushed);
  unsigned dice_base = reserve(f, kDiceQueue, total_dice, kDiceHighWater, kDicePushed);
  if (o.children) {
    const unsigned s0 = child_base + child_off, s1 = s0 + 1;
    const bool ok0 = s0 < f.cap.split_items, ok1 = s1 < f.cap.split_items;
    if (!ok0 || !ok1) set_overflow(f, kOverflowSplit);
    emit_children<K>(item, o, f.params.split, ok0 ? items + s0 : nullptr,
                     ok1 ? items + s1 : nullptr);
    if (ok0) store_release(f.split_ready + s0, f.epoch);
    if (ok1) store_release(f.split_ready + s1, f.epoch);
  }
  if (o.dice) {
    unsigned slot = dice_base + dice_off;
    if (slot >= f.cap.dice_items) {
      set_overflow(f, kOverflowDice);
    } else {
      emit_dice<K>(item, o, static_cast<DiceItem<K>*>(f.dice_items) + slot);
      store_release(f.dice_ready + slot, f.epoch);
    }
  }
  finish(f, n);
}

template <int K, bool Moving>
__device__ void dice_step(const DeviceFrame& f, unsigned idx) {
  bool ok = true;
  if (lane_id() == 0) ok = wait_ready(f, f.dice_ready, idx);
  ok = __shfl_sync(~0u, ok ? 1 : 0, 0) != 0;
  if (ok) {
    const DiceItem<K> di = load_record(static_cast<const DiceItem<K>*>(f.dice_items) + idx);
    warp_count(f, kDicePopped, lane_id() == 0 ? 1u : 0u);
    unsigned slot = dice_shade_grid<K, Moving>(f, di);
    if (slot != ~0u) {
      unsigned base = reserve(f, kSampleQueue, 1, kSampleHighWater, kSamplePushed);
      if (lane_id() == 0) {
        if (base >= f.cap.grids) {
          set_overflow(f, kOverflowSample);
        } else {
          __threadfence();  // the grid's vertices and record before its queue entry
          f.sample_items[base] = slot;
          store_release(f.sample_ready + base, f.epoch);
        }
      }
    }
  }
  finish(f, 1);
}

template <int K, bool Moving>
__device__ void sample_step(const DeviceFrame& f, unsigned idx) {
  bool ok = true;
  if (lane_id() == 0) ok = wait_ready(f, f.sample_ready, idx);
  ok = __shfl_sync(~0u, ok ? 1 : 0, 0) != 0;
  if (ok) {
    const unsigned slot = __ldcg(f.sample_items + idx);
    const GridRecord g = load_record(f.grids + slot);
    warp_count(f, kSamplePopped, lane_id() == 0 ? 1u : 0u);
    sample_grid<K, Moving>(f, g);
  }
  finish(f, 1);
}

// MinBlocks caps the registers (65536 / (MinBlocks * 128)) to raise occupancy at the price of
// spills; chosen by measurement (docs/gpu.md), --gpu-min-blocks picks another. K is the frame's
// motion key slots, Moving whether samples have their own time and lens position: a static
// frame runs the kernel it ran before motion blur existed.
template <int MinBlocks, int K, bool Moving>
__global__ void __launch_bounds__(kBlockThreads, MinBlocks) megakernel(DeviceFrame f) {
  // Seed the split queue with the primitives (the host set tail and outstanding).
  const unsigned gtid = blockIdx.x * blockDim.x + threadIdx.x;
  for (unsigned p = gtid; p < f.prim_count; p += gridDim.x * blockDim.x) {
    static_cast<PatchItem<float, K>*>(f.split_items)[p] = root_item<K>(f, p);
    store_release(f.split_ready + p, f.epoch);
  }
  unsigned idle = 0, idle_sleep = 64;
  for (;;) {
    if (overflowed(f)) break;
    unsigned n;
    unsigned first = claim(f, kSampleQueue, f.cap.grids, 1, n);
    if (n) {
      sample_step<K, Moving>(f, first);
      idle_sleep = 64;
      continue;
    }
    first = claim(f, kDiceQueue, f.cap.dice_items, 1, n);
    if (n) {
      dice_step<K, Moving>(f, first);
      idle_sleep = 64;
      continue;
    }
    first = claim(f, kSplitQueue, f.cap.split_items, 32, n);
    if (n) {
      split_step<K>(f, first, n);
      idle_sleep = 64;
      continue;
    }
    int left = 0;
    if (lane_id() == 0) left = load_relaxed(&f.q->outstanding);
    left = __shfl_sync(~0u, left, 0);
    if (left <= 0) break;
    ++idle;
    __nanosleep(idle_sleep);  // idle warps back off too, leaving the queue heads to workers
    idle_sleep = idle_sleep < 2048 ? idle_sleep * 2 : 2048;
  }
  warp_count(f, kIdleSpins, lane_id() == 0 ? idle : 0u);
}

using Kernel = void (*)(DeviceFrame);

// Static frames: every min-blocks variant. Moving frames: min blocks 1 only, per key count
// (each variant is a full kernel to compile; check_gpu_variant refuses the others).
Kernel megakernel_variant(int min_blocks, int slots, bool moving) {
  if (moving)
    return slots == 1   ? megakernel<1, 1, true>
           : slots == 2 ? megakernel<1, 2, true>
                        : megakernel<1, 4, true>;
  switch (min_blocks) {
    case 2:
      return megakernel<2, 1, false>;
    case 4:
      return megakernel<4, 1, false>;
    default:
      return megakernel<1, 1, false>;
  }
}

}  // namespace

int megakernel_blocks(int device, int min_blocks, int slots, bool moving) {
  int per_sm = 0, sms = 0;
  REYES_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(
      &per_sm, megakernel_variant(min_blocks, slots, moving), kBlockThreads, 0));
  REYES_CUDA_CHECK(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device));
  return per_sm * sms;
}

int megakernel_warps_per_block() {
  return kWarpsPerBlock;
}

void launch_megakernel(const DeviceFrame& f, int min_blocks, cudaStream_t stream) {
  int device = 0;
  REYES_CUDA_CHECK(cudaGetDevice(&device));
  const int slots = f.params.motion_slots;
  const bool moving = f.params.moving != 0;
  megakernel_variant(
      min_blocks, slots,
      moving)<<<megakernel_blocks(device, min_blocks, slots, moving), kBlockThreads, 0, stream>>>(
      f);
  REYES_CUDA_CHECK(cudaGetLastError());
}

}  // namespace reyes::gpu::detail
