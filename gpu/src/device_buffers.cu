// Device memory for frames (kept between frames, grown on overflow), the scene upload, one
// frame's launch sequence with CUDA-event timing, the overflow rerun loop and the copies back.
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "megakernel.h"

namespace reyes::gpu::detail {

namespace {

template <typename T>
struct DeviceArray {
  T* ptr = nullptr;
  size_t count = 0;
  // Grows (never shrinks); contents are not kept. `zero` clears new memory.
  void reserve(size_t n, bool zero = false) {
    if (n <= count && ptr) return;
    if (ptr) REYES_CUDA_CHECK(cudaFree(ptr));
    ptr = nullptr;
    count = 0;
    size_t bytes = std::max<size_t>(n, 1) * sizeof(T);
    REYES_CUDA_CHECK(cudaMalloc(&ptr, bytes));
    if (zero) REYES_CUDA_CHECK(cudaMemset(ptr, 0, bytes));
    count = std::max<size_t>(n, 1);
  }
  void upload(const std::vector<T>& v, cudaStream_t s) {
    reserve(v.size());
    if (!v.empty())
      REYES_CUDA_CHECK(
          cudaMemcpyAsync(ptr, v.data(), v.size() * sizeof(T), cudaMemcpyHostToDevice, s));
  }
  void download(std::vector<T>& v, size_t n, cudaStream_t s) const {
    v.resize(n);
    if (n) REYES_CUDA_CHECK(cudaMemcpyAsync(v.data(), ptr, n * sizeof(T), cudaMemcpyDeviceToHost, s));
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
  DeviceArray<Light> lights;
  DeviceArray<float> filter_table;
  DeviceArray<PatchItem<float>> split_items, split_items_next;
  DeviceArray<unsigned> split_ready, dice_ready, sample_ready, sample_items;
  DeviceArray<DiceItem> dice_items;
  DeviceArray<QueueState> q;
  DeviceArray<unsigned long long> counters;
  DeviceArray<LeafRecord> leaves;
  DeviceArray<GridRecord> grids;
  DeviceArray<float> P, N, u, v, Ci;
  DeviceArray<unsigned long long> keys;
  DeviceArray<float> color;
  DeviceArray<unsigned> winner_slot, winner_mp;
  DeviceArray<unsigned char> offsets;
  DeviceArray<int32_t> sample_xy;
  DeviceArray<unsigned long long> mp_table;  // resolve's hash table (cleared on the device)
  DeviceArray<uint2> collisions;
  std::string pattern_key;  // resolution, sampler and seed the pattern was made for
  DeviceArray<float> image;
  int blocks = 0;
  cudaEvent_t ev[8] = {};
};

std::mutex g_mutex;
Context* g_ctx = nullptr;

Context& context(int device) {
  if (!g_ctx) g_ctx = new Context();  // lives until exit (device memory freed by the driver)
  Context& c = *g_ctx;
  if (c.device != device) {
    REYES_CUDA_CHECK(cudaSetDevice(device));
    REYES_CUDA_CHECK(cudaStreamCreateWithFlags(&c.stream, cudaStreamNonBlocking));
    for (cudaEvent_t& e : c.ev) REYES_CUDA_CHECK(cudaEventCreate(&e));
    c.device = device;
    c.blocks = megakernel_blocks(device);
  }
  return c;
}

void allocate(Context& c, const Capacities& cap, const FrameParams& p, uint32_t sample_count,
              size_t pixels) {
  // Ready flags start at zero and hold epochs, so a grown array is zeroed once.
  if (cap.split_items > c.split_items.count) {
    c.split_items.reserve(cap.split_items);
    c.split_items_next.reserve(cap.split_items);
    c.split_ready.reserve(cap.split_items, true);
  }
  if (cap.dice_items > c.dice_items.count) {
    c.dice_items.reserve(cap.dice_items);
    c.dice_ready.reserve(cap.dice_items, true);
  }
  if (cap.grids > c.grids.count) {
    c.grids.reserve(cap.grids);
    c.sample_items.reserve(cap.grids);
    c.sample_ready.reserve(cap.grids, true);
  }
  c.leaves.reserve(cap.leaves);
  if (cap.vertices > c.P.count / 3) {
    c.P.reserve(size_t(cap.vertices) * 3);
    c.N.reserve(size_t(cap.vertices) * 3);
    c.Ci.reserve(size_t(cap.vertices) * 3);
    c.u.reserve(cap.vertices);
    c.v.reserve(cap.vertices);
  }
  c.q.reserve(1);
  c.counters.reserve(kCounterCount);
  c.keys.reserve(sample_count);
  c.color.reserve(size_t(sample_count) * 3);
  if (c.offsets.count < size_t(sample_count) * 2) c.pattern_key.clear();
  c.offsets.reserve(size_t(sample_count) * 2);
  c.sample_xy.reserve(size_t(sample_count) * 2);
  if (p.keep_winners) {
    c.winner_slot.reserve(sample_count);
    c.winner_mp.reserve(sample_count);
  }
  c.image.reserve(pixels * size_t(p.moments ? 12 : 5));
  // The resolve's table: a power of two >= 2 x the vertex capacity (> 2 x any frame's
  // micropolygon count); each frame uses and clears only the part its micropolygons need.
  size_t table = 1024;
  while (table < 2 * size_t(cap.vertices)) table <<= 1;
  c.mp_table.reserve(table);
  c.collisions.reserve(cap.collisions);
}

DeviceFrame device_frame(Context& c, const FrameParams& p, uint32_t prim_count,
                         uint32_t sample_count) {
  DeviceFrame f;
  f.params = p;
  f.patches = c.patches.ptr;
  f.prims = c.prims.ptr;
  f.materials = c.materials.ptr;
  f.lights = c.lights.ptr;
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
  return f;
}

float elapsed(cudaEvent_t a, cudaEvent_t b) {
  float ms = 0;
  REYES_CUDA_CHECK(cudaEventElapsedTime(&ms, a, b));
  return ms;
}

uint32_t grow(uint32_t v) {
  // x4: an overflow stops the frame at the first full buffer, so each rerun may find the next.
  uint64_t n = uint64_t(v) * 4;
  if (n > 0xffffffffull / 2) throw std::runtime_error("GPU frame: a queue would exceed 2^31 items");
  return uint32_t(n);
}

}  // namespace

bool probe_device(std::string* reason, std::string* name) {
  int count = 0;
  cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess) {
    if (reason) *reason = std::string("cudaGetDeviceCount: ") + cudaGetErrorString(e);
    cudaGetLastError();
    return false;
  }
  if (count == 0) {
    if (reason) *reason = "no CUDA device";
    return false;
  }
  cudaDeviceProp prop;
  e = cudaGetDeviceProperties(&prop, 0);
  if (e != cudaSuccess) {
    if (reason) *reason = std::string("cudaGetDeviceProperties: ") + cudaGetErrorString(e);
    return false;
  }
  if (prop.major < 9) {
    if (reason)
      *reason = std::string(prop.name) + " is compute capability " + std::to_string(prop.major) +
                "." + std::to_string(prop.minor) + "; this build has sm_90 code only";
    return false;
  }
  if (name) *name = prop.name;
  return true;
}

double measure_copy_bandwidth(size_t bytes, int repeats) {
  std::lock_guard<std::mutex> lock(g_mutex);
  Context& c = context(0);
  void *a = nullptr, *b = nullptr;
  REYES_CUDA_CHECK(cudaMalloc(&a, bytes));
  REYES_CUDA_CHECK(cudaMalloc(&b, bytes));
  REYES_CUDA_CHECK(cudaMemsetAsync(a, 1, bytes, c.stream));
  REYES_CUDA_CHECK(cudaMemcpyAsync(b, a, bytes, cudaMemcpyDeviceToDevice, c.stream));  // warm-up
  std::vector<float> times;
  for (int r = 0; r < repeats; ++r) {
    REYES_CUDA_CHECK(cudaEventRecord(c.ev[0], c.stream));
    REYES_CUDA_CHECK(cudaMemcpyAsync(b, a, bytes, cudaMemcpyDeviceToDevice, c.stream));
    REYES_CUDA_CHECK(cudaEventRecord(c.ev[1], c.stream));
    REYES_CUDA_CHECK(cudaEventSynchronize(c.ev[1]));
    times.push_back(elapsed(c.ev[0], c.ev[1]));
  }
  REYES_CUDA_CHECK(cudaFree(a));
  REYES_CUDA_CHECK(cudaFree(b));
  std::sort(times.begin(), times.end());
  const double ms = times[times.size() / 2];
  return 2.0 * double(bytes) / (ms * 1e-3) / 1e9;  // read + write
}

FrameResult run_frame(const FrameRequest& req) {
  std::lock_guard<std::mutex> lock(g_mutex);
  const HostScene& hs = *req.scene;
  Context& c = context(req.device);
  cudaStream_t s = c.stream;
  FrameParams p = hs.params;
  p.keep_winners = req.keep_stage_data ? 1 : 0;
  const int W = p.target.width, H = p.target.height, spp = p.target.sampler.spp();
  const uint64_t samples64 = uint64_t(W) * uint64_t(H) * uint64_t(spp);
  if (samples64 >= (1ull << 31))
    throw std::runtime_error("GPU frame: " + std::to_string(samples64) +
                             " samples exceed the sample buffer's 2^31 limit");
  const uint32_t sample_count = uint32_t(samples64);
  const uint32_t prim_count = uint32_t(hs.patches.size());

  // Upload (not timed as part of the frame).
  c.patches.upload(hs.patches, s);
  c.prims.upload(hs.prims, s);
  c.materials.upload(hs.materials, s);
  c.lights.upload(hs.lights, s);
  c.filter_table.upload(hs.filter_table, s);
  if (req.initial_capacity) {
    const uint32_t n = req.initial_capacity;
    c.cap.split_items = c.cap.dice_items = c.cap.grids = c.cap.leaves = n;
    c.cap.vertices = n * 16;
  }
  c.cap.split_items = std::max(c.cap.split_items, prim_count * 2 + 64);
  c.cap.leaves = std::max(c.cap.leaves, prim_count * 2 + 64);

  FrameResult r;
  r.channels = p.moments ? 12 : 5;
  for (int attempt = 1;; ++attempt) {
    if (attempt > 32) throw std::runtime_error("GPU frame: queues still overflow after 32 reruns");
    allocate(c, c.cap, p, sample_count, size_t(W) * size_t(H));
    ++c.epoch;
    if (c.epoch == 0) ++c.epoch;
    DeviceFrame f = device_frame(c, p, prim_count, sample_count);
    const SamplerParams& sp = p.target.sampler;
    const std::string key = std::to_string(W) + "x" + std::to_string(H) + ":" +
                            std::to_string(sp.strata_x) + "," + std::to_string(sp.strata_y) +
                            ":" + std::to_string(sp.seed) + ":" + std::to_string(sp.jitter);
    if (key != c.pattern_key) {
      launch_sample_pattern(f, c.sample_xy.ptr, s);
      c.pattern_key = key;
    }
    // The rasterizer reads positions from the table (REYES_GPU_SAMPLE_TABLE=0: re-hash them;
    // the same values either way).
    const char* table_env = std::getenv("REYES_GPU_SAMPLE_TABLE");
    if (!(table_env && table_env[0] == '0')) f.params.target.sample_xy = c.sample_xy.ptr;
    QueueState qs;
    std::memset(&qs, 0, sizeof(qs));
    qs.tail[kSplitQueue] = prim_count;
    qs.outstanding = int(prim_count);
    REYES_CUDA_CHECK(cudaMemcpyAsync(c.q.ptr, &qs, sizeof(qs), cudaMemcpyHostToDevice, s));
    REYES_CUDA_CHECK(cudaStreamSynchronize(s));

    // ---- the timed frame: patches on the device -> resolved image on the device ----
    REYES_CUDA_CHECK(cudaEventRecord(c.ev[0], s));
    REYES_CUDA_CHECK(cudaMemsetAsync(c.counters.ptr, 0, kCounterCount * sizeof(unsigned long long), s));
    launch_clear(f, s);
    REYES_CUDA_CHECK(cudaEventRecord(c.ev[1], s));
    float split_ms = 0, dice_ms = 0, sample_ms = 0;
    int levels = 0;
    if (req.schedule == Schedule::kMegakernel) {
      if (prim_count) launch_megakernel(f, c.blocks, s);
    } else {
      levels = run_multipass(f, c.device, s, &split_ms, &dice_ms, &sample_ms);
    }
    REYES_CUDA_CHECK(cudaEventRecord(c.ev[2], s));
    launch_resolve(f, c.device, s);
    REYES_CUDA_CHECK(cudaEventRecord(c.ev[3], s));
    launch_filter(f, s);
    REYES_CUDA_CHECK(cudaEventRecord(c.ev[4], s));
    REYES_CUDA_CHECK(cudaEventSynchronize(c.ev[4]));
    REYES_CUDA_CHECK(cudaGetLastError());

    REYES_CUDA_CHECK(cudaMemcpyAsync(r.counters, c.counters.ptr, sizeof(r.counters),
                                     cudaMemcpyDeviceToHost, s));
    REYES_CUDA_CHECK(cudaMemcpyAsync(&qs, c.q.ptr, sizeof(qs), cudaMemcpyDeviceToHost, s));
    REYES_CUDA_CHECK(cudaStreamSynchronize(s));
    const unsigned long long ov = r.counters[kOverflow];
    if (ov) {
      // Never a silently incomplete image: grow what overflowed (x4) and render the frame again.
      if (ov & kOverflowSplit) c.cap.split_items = grow(c.cap.split_items);
      if (ov & kOverflowDice) c.cap.dice_items = grow(c.cap.dice_items);
      if (ov & (kOverflowGrids | kOverflowSample)) c.cap.grids = grow(c.cap.grids);
      if (ov & kOverflowVertices) c.cap.vertices = grow(c.cap.vertices);
      if (ov & kOverflowLeaves) c.cap.leaves = grow(c.cap.leaves);
      if (ov & kOverflowCollisions) c.cap.collisions = grow(c.cap.collisions);
      r.attempts = attempt + 1;
      continue;
    }
    if (req.schedule == Schedule::kMegakernel && qs.outstanding != 0)
      throw std::runtime_error("GPU frame: megakernel ended with " +
                               std::to_string(qs.outstanding) + " items outstanding");
    r.counters[kSplitLevels] = uint64_t(levels);
    r.counters[kResolveCollisionEntries] = qs.collision_count;
    r.frame_ms = elapsed(c.ev[0], c.ev[4]);
    r.stage_ms["clear"] = elapsed(c.ev[0], c.ev[1]);
    if (req.schedule == Schedule::kMegakernel) {
      r.stage_ms["megakernel"] = elapsed(c.ev[1], c.ev[2]);
    } else {
      r.stage_ms["bound_split"] = split_ms;
      r.stage_ms["dice_shade"] = dice_ms;
      r.stage_ms["sample"] = sample_ms;
    }
    r.stage_ms["resolve"] = elapsed(c.ev[2], c.ev[3]);
    r.stage_ms["filter"] = elapsed(c.ev[3], c.ev[4]);
    r.capacities = c.cap;
    r.blocks = c.blocks;
    r.workers = c.blocks * megakernel_warps_per_block();

    // ---- copies back (not timed) ----
    c.image.download(r.image, size_t(W) * size_t(H) * size_t(r.channels), s);
    if (req.keep_stage_data) {
      const size_t nl = std::min<size_t>(qs.leaf_count, c.cap.leaves);
      const size_t ng = std::min<size_t>(qs.grid_count, c.cap.grids);
      const size_t nv = std::min<size_t>(qs.vertex_count, c.cap.vertices);
      c.leaves.download(r.leaves, nl, s);
      c.grids.download(r.grids, ng, s);
      c.P.download(r.P, nv * 3, s);
      c.N.download(r.N, nv * 3, s);
      c.Ci.download(r.Ci, nv * 3, s);
      c.u.download(r.u, nv, s);
      c.v.download(r.v, nv, s);
      static_assert(sizeof(uint64_t) == sizeof(unsigned long long), "64-bit keys");
      r.keys.resize(sample_count);
      REYES_CUDA_CHECK(cudaMemcpyAsync(r.keys.data(), c.keys.ptr, size_t(sample_count) * 8,
                                       cudaMemcpyDeviceToHost, s));
      c.color.download(r.color, size_t(sample_count) * 3, s);
      c.winner_slot.download(r.winner_slot, sample_count, s);
      c.winner_mp.download(r.winner_mp, sample_count, s);
    }
    REYES_CUDA_CHECK(cudaStreamSynchronize(s));
    return r;
  }
}

}  // namespace reyes::gpu::detail
