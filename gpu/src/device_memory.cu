// Device memory for frames (see device_memory.cuh).
#include <map>

#include "device_memory.cuh"
#include "reyes/core/pixel_pipeline.h"
#include "reyes/frame/resource_limits.h"

namespace reyes::gpu::detail {

namespace {

std::mutex g_mutex;
// One context per device, alive until exit (the driver frees device memory then).
std::map<int, Context*> g_contexts;
// Per device: bytes reyes's arrays hold, and the limit on them (callers hold g_mutex).
std::map<int, uint64_t> g_held, g_limit;

int current_device() {
  int d = 0;
  REYES_CUDA_CHECK(cudaGetDevice(&d));
  return d;
}

[[noreturn]] void refuse_allocation(size_t bytes, uint64_t held, uint64_t limit, bool device_out) {
  size_t free_b = 0, total_b = 0;
  cudaMemGetInfo(&free_b, &total_b);
  std::string what = "GPU out of memory: the frame needs another " + format_bytes(double(bytes)) +
                     " of device memory (reyes holds " + format_bytes(double(held)) + "; ";
  what += device_out ? "the device has " + format_bytes(double(free_b)) + " free of " +
                           format_bytes(double(total_b))
                     : "--gpu-max-memory is " + format_bytes(double(limit));
  throw DeviceMemoryRefused(what +
                            "); lower --resolution or --spp, raise --shading-rate, raise "
                            "--gpu-max-memory, or use --backend cpu");
}

}  // namespace

void* device_malloc(size_t bytes) {
  const int d = current_device();
  uint64_t& held = g_held[d];
  const uint64_t limit = g_limit[d];
  if (limit && held + bytes > limit) refuse_allocation(bytes, held, limit, false);
  void* p = nullptr;
  const cudaError_t e = cudaMalloc(&p, bytes);
  if (e == cudaErrorMemoryAllocation) {
    cudaGetLastError();  // not sticky: clear it, the device stays usable
    refuse_allocation(bytes, held, limit, true);
  }
  REYES_CUDA_CHECK(e);
  held += bytes;
  return p;
}

void device_free(void* ptr, size_t bytes) {
  uint64_t& held = g_held[current_device()];
  REYES_CUDA_CHECK(cudaFree(ptr));
  held -= std::min<uint64_t>(held, bytes);
}

void set_device_memory_limit(uint64_t bytes) {
  g_limit[current_device()] = bytes;
}
uint64_t device_memory_limit() {
  return g_limit[current_device()];
}
uint64_t device_bytes_held() {
  return g_held[current_device()];
}

std::mutex& context_mutex() {
  return g_mutex;
}

Context& context(int device) {
  Context*& slot = g_contexts[device];
  if (!slot) slot = new Context();
  Context& c = *slot;
  REYES_CUDA_CHECK(cudaSetDevice(device));
  if (c.device != device) {
    REYES_CUDA_CHECK(cudaStreamCreateWithFlags(&c.stream, cudaStreamNonBlocking));
    for (cudaEvent_t& e : c.ev) REYES_CUDA_CHECK(cudaEventCreate(&e));
    c.device = device;
    REYES_CUDA_CHECK(
        cudaDeviceGetAttribute(&c.multiprocessors, cudaDevAttrMultiProcessorCount, device));
  }
  return c;
}

void release_arrays(Context& c, bool keep_image) {
  c.for_each_array([&](auto& array) {
    if (!keep_image || static_cast<const void*>(&array) != &c.image) array.release();
  });
  c.pattern_key.clear();
}

namespace {

// Every array a frame grows, at the size a frame of (cap, p, sample_count, pixels) needs, as
// visit(array, count, zero): allocate reserves them and frame_bytes adds up what they would
// hold, so the memory budget is always what allocate does.
template <typename Visit>
void visit_frame_arrays(Context& c, const Capacities& cap, const FrameParams& p,
                        uint32_t sample_count, size_t pixels, Visit&& visit) {
  // Ready flags start at zero and hold epochs, so a grown array is zeroed once (reserve zeroes
  // only what it allocates). Items are as wide as the frame's motion keys.
  const size_t split_bytes = split_item_bytes(p.motion_slots);
  visit(c.split_items, size_t(cap.split_items) * split_bytes, false);
  visit(c.split_items_next, size_t(cap.split_items) * split_bytes, false);
  visit(c.split_ready, cap.split_items, true);
  visit(c.dice_items, size_t(cap.dice_items) * dice_item_bytes(p.motion_slots), false);
  visit(c.dice_ready, cap.dice_items, true);
  visit(c.grids, cap.grids, false);
  visit(c.sample_items, cap.grids, false);
  visit(c.sample_ready, cap.grids, true);
  visit(c.leaves, cap.leaves, false);
  visit(c.P, size_t(cap.vertices) * 3, false);
  visit(c.N, size_t(cap.vertices) * 3, false);
  visit(c.Ci, size_t(cap.vertices) * 3, false);
  visit(c.u, cap.vertices, false);
  visit(c.v, cap.vertices, false);
  // Indexed with the frame's vertex capacity as the key stride (cap.vertices only grows).
  if (p.motion_slots > 1) visit(c.P_later, size_t(p.motion_slots - 1) * cap.vertices * 3, false);
  visit(c.q, 1, false);
  visit(c.counters, kCounterCount, false);
  visit(c.keys, sample_count, false);
  visit(c.color, size_t(sample_count) * 3, false);
  visit(c.offsets, size_t(sample_count) * 2, false);
  visit(c.sample_xy, size_t(sample_count) * 2, false);
  if (p.moving) {
    const uint64_t n = window_time_lens_count(p.target);
    visit(c.time_lens, n * 3, false);
    visit(c.time_stratum_sample, n, false);
  }
  if (p.keep_winners) {
    visit(c.winner_slot, sample_count, false);
    visit(c.winner_mp, sample_count, false);
  }
  visit(c.image, pixels * size_t(pixel_channel_count(p.moments != 0)), false);
  // The resolve's table: a power of two >= 2 x the vertex capacity (> 2 x any frame's
  // micropolygon count); each frame uses and clears only the part its micropolygons need.
  size_t table = 1024;
  while (table < 2 * size_t(cap.vertices)) table <<= 1;
  visit(c.mp_table, table, false);
  visit(c.collisions, cap.collisions, false);
}

}  // namespace

void allocate(Context& c, const Capacities& cap, const FrameParams& p, uint32_t sample_count,
              size_t pixels) {
  // A pattern array that grows loses its contents: make the frame recompute the pattern.
  if (c.offsets.count < size_t(sample_count) * 2) c.pattern_key.clear();
  if (p.moving && c.time_lens.count < window_time_lens_count(p.target) * 3) c.pattern_key.clear();
  visit_frame_arrays(c, cap, p, sample_count, pixels,
                     [](auto& array, size_t n, bool zero) { array.reserve(n, zero); });
}

uint64_t frame_bytes(Context& c, const Capacities& cap, const FrameParams& p, uint32_t sample_count,
                     size_t pixels) {
  uint64_t held = device_bytes_held();
  visit_frame_arrays(c, cap, p, sample_count, pixels, [&](auto& array, size_t n, bool) {
    held = held - array.bytes() + array.bytes_after_reserve(n);
  });
  return held;
}

DeviceFrame device_frame(Context& c, const FrameParams& p, uint32_t prim_count,
                         uint32_t sample_count) {
  DeviceFrame f;
  f.params = p;
  f.patches = c.patches.ptr;
  f.prims = c.prims.ptr;
  f.materials = c.materials.ptr;
  f.variables = c.variables.ptr;
  f.lights = c.lights.ptr;
  f.displacements = c.displacements.ptr;
  f.texels = c.texels.ptr;
  f.filter_table = c.filter_table.ptr;
  f.prim_count = prim_count;
  f.epoch = c.epoch;
  f.cap = c.cap;
  f.split_items = c.split_items.ptr;
  f.split_items_next = c.split_items_next.ptr;
  f.split_ready = c.split_ready.ptr;
  f.dice_items = c.dice_items.ptr;
  f.dice_ready = c.dice_ready.ptr;
  f.sample_items = c.sample_items.ptr;
  f.sample_ready = c.sample_ready.ptr;
  f.q = c.q.ptr;
  f.counters = c.counters.ptr;
  f.leaves = c.leaves.ptr;
  f.grids = c.grids.ptr;
  f.P = c.P.ptr;
  f.P_later = p.motion_slots > 1 ? c.P_later.ptr : nullptr;
  f.N = c.N.ptr;
  f.u = c.u.ptr;
  f.v = c.v.ptr;
  f.Ci = c.Ci.ptr;
  f.keys = c.keys.ptr;
  f.color = c.color.ptr;
  f.winner_slot = p.keep_winners ? c.winner_slot.ptr : nullptr;
  f.winner_mp = p.keep_winners ? c.winner_mp.ptr : nullptr;
  f.offsets = c.offsets.ptr;
  f.mp_table = c.mp_table.ptr;
  f.mp_table_cap = uint32_t(c.mp_table.count);
  f.collisions = c.collisions.ptr;
  f.image = c.image.ptr;
  f.sample_count = sample_count;
  f.multiprocessors = c.multiprocessors;
  return f;
}

}  // namespace reyes::gpu::detail
