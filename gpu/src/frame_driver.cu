// One GPU frame: upload the scene, run attempts (the timed launch sequence) until none
// overflows, download the results. Also the device probe and the copy-bandwidth measurement.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "device_memory.cuh"
#include "kernels.cuh"
#include "reyes/core/pixel_pipeline.h"
#include "reyes/frame/resource_limits.h"

namespace reyes::gpu::detail {

namespace {

float elapsed(cudaEvent_t a, cudaEvent_t b) {
  float ms = 0;
  REYES_CUDA_CHECK(cudaEventElapsedTime(&ms, a, b));
  return ms;
}

uint32_t grow(uint32_t v) {
  // x4: an overflow stops the frame at the first full buffer, so each rerun may find the next.
  uint64_t n = uint64_t(v) * 4;
  if (n > 0xffffffffull / 2)
    throw ResourceLimitExceeded(
        "GPU frame: a work queue or grid pool would exceed 2^31 items; raise --shading-rate or "
        "lower --resolution, or use --backend cpu");
  return uint32_t(n);
}

// The scene's arrays and the host data they hold, as visit(array, data).
template <typename Visit>
void visit_scene_arrays(Context& c, const HostScene& hs, Visit&& visit) {
  visit(c.patches, hs.patches);
  visit(c.prims, hs.prims);
  visit(c.materials, hs.materials);
  visit(c.variables, hs.variables);
  visit(c.lights, hs.lights);
  visit(c.displacements, hs.displacements);
  visit(c.texels, hs.texels);
  visit(c.filter_table, hs.filter_table);
}

// Scene data (not timed as part of the frame).
void upload_scene(Context& c, const HostScene& hs) {
  visit_scene_arrays(c, hs, [&](auto& array, const auto& data) { array.upload(data, c.stream); });
}

// The bytes uploading the scene would add to what reyes holds.
double scene_bytes_to_add(Context& c, const HostScene& hs) {
  double add = 0;
  visit_scene_arrays(c, hs, [&](auto& array, const auto& data) {
    add += double(array.bytes_after_reserve(data.size())) - double(array.bytes());
  });
  return add;
}

// The frame's starting capacities: the ones earlier frames grew to, or initial_capacity, and
// room for every primitive.
void start_capacities(Context& c, const HostScene& hs, const GpuSettings& gpu) {
  if (gpu.initial_capacity) {
    const uint32_t n = gpu.initial_capacity;
    c.cap.split_items = c.cap.dice_items = c.cap.grids = c.cap.leaves = n;
    c.cap.vertices = n * 16;
  }
  const uint32_t prims = uint32_t(hs.prims.size());
  c.cap.split_items = std::max(c.cap.split_items, prims * 2 + 64);
  c.cap.leaves = std::max(c.cap.leaves, prims * 2 + 64);
}

// The device memory a frame may use: the device's (what is free and what reyes holds, which it
// gives back when its arrays grow), or --gpu-max-memory when that is less.
struct DeviceBudget {
  double may;  // bytes
  bool limited_by_flag;
};

DeviceBudget device_budget() {
  size_t free_b = 0, total_b = 0;
  REYES_CUDA_CHECK(cudaMemGetInfo(&free_b, &total_b));
  const double device = double(free_b) + double(device_bytes_held());
  const uint64_t limit = device_memory_limit();
  return DeviceBudget{limit ? std::min(device, double(limit)) : device,
                      limit && double(limit) < device};
}

// The frame's parameters for a band of `rows` pixel rows starting at y0 (the whole frame when
// rows >= H): its sample window is the band and the rows its filter support reaches.
FrameParams band_params(FrameParams p, int H, int y0, int rows) {
  p.band_row0 = y0;
  p.band_rows = std::min(rows, H - y0);
  const bool whole = p.band_rows == H;
  p.target.row0 = whole ? 0 : std::max(0, y0 - p.filter_ry);
  p.target.rows = whole ? 0 : std::min(H, y0 + rows + p.filter_ry) - p.target.row0;
  return p;
}

uint64_t band_samples(const FrameParams& band, int W, int spp) {
  return uint64_t(W) * uint64_t(window_rows(band.target)) * uint64_t(spp);
}

// The tallest band of `rows` rows: one whose filter reaches rows above and below it (the whole
// frame when rows >= H).
FrameParams tallest_band(const FrameParams& p, int H, int rows) {
  return band_params(p, H, rows >= H ? 0 : std::min(p.filter_ry, H - rows), rows);
}

// What reyes holds on the device once such a band is allocated at the context's capacities
// (without its sample buffer: with_samples false).
double band_bytes(Context& c, const HostScene& hs, const FrameParams& p, int W, int H, int spp,
                  int rows, bool with_samples = true) {
  const FrameParams band = tallest_band(p, H, rows);
  const uint64_t samples = with_samples ? band_samples(band, W, spp) : 0;
  return scene_bytes_to_add(c, hs) +
         double(frame_bytes(c, c.cap, band, uint32_t(std::min<uint64_t>(samples, 0xffffffffu)),
                            size_t(W) * size_t(H)));
}

[[noreturn]] void refuse_frame(Context& c, const HostScene& hs, const FrameParams& p,
                               const DeviceBudget& b, int W, int H, int spp, int rows,
                               const std::string& why) {
  const double need = band_bytes(c, hs, p, W, H, spp, rows);
  const double without_samples = band_bytes(c, hs, p, W, H, spp, rows, false);
  const std::string what =
      rows >= H ? "the frame"
                : "a band of " + std::to_string(rows) + " row" + (rows == 1 ? "" : "s");
  throw ResourceLimitExceeded(
      "GPU out of memory: " + what + " needs " + format_bytes(need) + " of device memory (its " +
      "sample buffer " + format_bytes(need - without_samples) + ", " + std::to_string(W) + " x " +
      std::to_string(spp) + " samples a row; the image, the scene" +
      (p.moving ? ", the time/lens pattern" : "") + " and the geometry queues and pools " +
      format_bytes(without_samples) + "), more than the " + format_bytes(b.may) + " it may use (" +
      (b.limited_by_flag ? "--gpu-max-memory" : "free on the device") + "); " + why +
      "lower --resolution or --spp, raise --shading-rate, raise --gpu-max-memory, or use " +
      "--backend cpu");
}

// Rows per band: the whole frame when it fits (or the band_rows asked for); else the tallest
// band that fits, counted as allocate() will hold it at the context's capacities (the scene,
// queues, grid pools and image included: every band runs the frame's whole geometry). A frame
// that must keep every sample (stage data), or whose one-row band does not fit, is refused.
int band_rows_for(Context& c, const HostScene& hs, const FrameParams& p, const GpuSettings& gpu,
                  int W, int H, int spp) {
  const DeviceBudget b = device_budget();
  // Stage data hold every sample of the frame at once: bands do not apply.
  const int asked = gpu.band_rows > 0 && !p.keep_winners ? std::min(gpu.band_rows, H) : H;
  // Sample indices are 32-bit: a buffer holds fewer than 2^31 samples.
  auto fits = [&](int rows) {
    return band_samples(tallest_band(p, H, rows), W, spp) < (1ull << 31) &&
           band_bytes(c, hs, p, W, H, spp, rows) <= b.may;
  };
  if (fits(asked)) return asked;
  if (p.keep_winners)
    refuse_frame(c, hs, p, b, W, H, spp, H, "stage data keep every sample at once; ");
  if (!fits(1)) refuse_frame(c, hs, p, b, W, H, spp, 1, "not even one row of samples fits; ");
  int lo = 1, hi = asked - 1;  // fits(lo), and the answer is at most hi
  while (lo < hi) {
    const int mid = lo + (hi - lo + 1) / 2;
    if (fits(mid))
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

// Grows whatever overflowed (x4) for the next attempt.
void grow_overflowed(Capacities& cap, unsigned long long ov) {
  if (ov & kOverflowSplit) cap.split_items = grow(cap.split_items);
  if (ov & kOverflowDice) cap.dice_items = grow(cap.dice_items);
  if (ov & (kOverflowGrids | kOverflowSample)) cap.grids = grow(cap.grids);
  if (ov & kOverflowVertices) cap.vertices = grow(cap.vertices);
  if (ov & kOverflowLeaves) cap.leaves = grow(cap.leaves);
  if (ov & kOverflowCollisions) cap.collisions = grow(cap.collisions);
}

// One run of the frame at the context's capacities: the timed sequence clear -> schedule ->
// resolve -> filter, then the counters and queue state. Returns the overflow bits (0: done).
unsigned long long attempt(Context& c, const FrameRequest& req, const FrameParams& p,
                           uint32_t prim_count, uint32_t sample_count, QueueState& qs,
                           FrameResult& r) {
  const cudaStream_t s = c.stream;
  const GpuSettings& gpu = req.gpu;
  const int W = p.target.width, H = p.target.height;
  allocate(c, c.cap, p, sample_count, size_t(W) * size_t(H));
  ++c.epoch;
  if (c.epoch == 0) ++c.epoch;
  DeviceFrame f = device_frame(c, p, prim_count, sample_count);
  const SamplerParams& sp = p.target.sampler;
  const std::string key =
      std::to_string(W) + "x" + std::to_string(H) + "@" + std::to_string(p.target.row0) + "+" +
      std::to_string(p.target.rows) + ":" + std::to_string(sp.strata_x) + "," +
      std::to_string(sp.strata_y) + ":" + std::to_string(sp.seed) + ":" +
      std::to_string(sp.jitter) + ":" +
      (p.moving ? std::string(time_lens_name(sp.time_lens)) + ":" + std::to_string(sp.repeat_tile)
                : std::string("static"));
  if (key != c.pattern_key) {
    launch_sample_pattern(f, c.sample_xy.ptr, s);
    if (p.moving) launch_time_lens_pattern(f, c.time_lens.ptr, c.time_stratum_sample.ptr, s);
    c.pattern_key = key;
  }
  // The rasterizer reads positions from the table, or re-hashes them (the same values).
  if (gpu.sample_table) f.params.target.sample_xy = c.sample_xy.ptr;
  if (p.moving) {
    f.params.target.time_lens = c.time_lens.ptr;
    f.params.target.time_stratum_sample = c.time_stratum_sample.ptr;
  }
  std::memset(&qs, 0, sizeof(qs));
  qs.tail[kSplitQueue] = prim_count;
  qs.outstanding = int(prim_count);
  REYES_CUDA_CHECK(cudaMemcpyAsync(c.q.ptr, &qs, sizeof(qs), cudaMemcpyHostToDevice, s));
  REYES_CUDA_CHECK(cudaStreamSynchronize(s));

  // ---- the timed frame: patches on the device -> resolved image on the device ----
  REYES_CUDA_CHECK(cudaEventRecord(c.ev[0], s));
  REYES_CUDA_CHECK(
      cudaMemsetAsync(c.counters.ptr, 0, kCounterCount * sizeof(unsigned long long), s));
  launch_clear(f, s);
  if (gpu.inject_trap) launch_injected_trap(s);
  REYES_CUDA_CHECK(cudaEventRecord(c.ev[1], s));
  float split_ms = 0, dice_ms = 0, sample_ms = 0;
  int levels = 0;
  const bool megakernel = gpu.schedule == GpuSchedule::kMegakernel;
  if (megakernel) {
    if (prim_count) launch_megakernel(f, gpu.megakernel_min_blocks, s);
  } else {
    levels = run_multipass(f, c.device, s, &split_ms, &dice_ms, &sample_ms);
  }
  REYES_CUDA_CHECK(cudaEventRecord(c.ev[2], s));
  launch_resolve(f, gpu.resolve, s);
  REYES_CUDA_CHECK(cudaEventRecord(c.ev[3], s));
  launch_filter(f, gpu.filter, s);
  REYES_CUDA_CHECK(cudaEventRecord(c.ev[4], s));
  REYES_CUDA_CHECK(cudaEventSynchronize(c.ev[4]));
  REYES_CUDA_CHECK(cudaGetLastError());

  REYES_CUDA_CHECK(
      cudaMemcpyAsync(r.counters, c.counters.ptr, sizeof(r.counters), cudaMemcpyDeviceToHost, s));
  REYES_CUDA_CHECK(cudaMemcpyAsync(&qs, c.q.ptr, sizeof(qs), cudaMemcpyDeviceToHost, s));
  REYES_CUDA_CHECK(cudaStreamSynchronize(s));
  const unsigned long long ov = r.counters[kOverflow];
  if (ov) return ov;
  if (megakernel && qs.outstanding != 0)
    throw DeviceFault("GPU fault: the megakernel ended with " + std::to_string(qs.outstanding) +
                      " items outstanding");
  r.counters[kSplitLevels] = uint64_t(levels);
  r.counters[kResolveCollisionEntries] = qs.collision_count;
  r.frame_ms = elapsed(c.ev[0], c.ev[4]);
  r.stage_ms["clear"] = elapsed(c.ev[0], c.ev[1]);
  if (megakernel) {
    r.stage_ms["megakernel"] = elapsed(c.ev[1], c.ev[2]);
  } else {
    r.stage_ms["bound_split"] = split_ms;
    r.stage_ms["dice_shade"] = dice_ms;
    r.stage_ms["sample"] = sample_ms;
  }
  r.stage_ms["resolve"] = elapsed(c.ev[2], c.ev[3]);
  r.stage_ms["filter"] = elapsed(c.ev[3], c.ev[4]);
  r.capacities = c.cap;
  r.blocks = megakernel_blocks(c.device, gpu.megakernel_min_blocks, p.motion_slots, p.moving != 0);
  r.workers = r.blocks * megakernel_warps_per_block();
  return 0;
}

// The image, and with stage data every stage's records (not timed).
void download(Context& c, const FrameRequest& req, const QueueState& qs, uint32_t sample_count,
              size_t pixels, FrameResult& r) {
  const cudaStream_t s = c.stream;
  c.image.download(r.image, pixels * size_t(r.channels), s);
  if (req.keep_stage_data) {
    const size_t nl = std::min<size_t>(qs.leaf_count, c.cap.leaves);
    const size_t ng = std::min<size_t>(qs.grid_count, c.cap.grids);
    const size_t nv = std::min<size_t>(qs.vertex_count, c.cap.vertices);
    c.leaves.download(r.leaves, nl, s);
    c.grids.download(r.grids, ng, s);
    c.P.download(r.P, nv * 3, s);
    // Later keys: each key's used vertices, packed key-major (stride nv).
    const int later = req.scene->params.motion_slots - 1;
    r.P_later.resize(size_t(later) * nv * 3);
    for (int k = 0; k < later && nv; ++k)
      REYES_CUDA_CHECK(cudaMemcpyAsync(r.P_later.data() + size_t(k) * nv * 3,
                                       c.P_later.ptr + size_t(k) * c.cap.vertices * 3,
                                       nv * 3 * sizeof(float), cudaMemcpyDeviceToHost, s));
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
}

}  // namespace

bool probe_device(int device, std::string* reason, std::string* name) {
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
  if (device < 0 || device >= count) {
    if (reason)
      *reason =
          "no CUDA device " + std::to_string(device) + " (" + std::to_string(count) + " present)";
    return false;
  }
  cudaDeviceProp prop;
  e = cudaGetDeviceProperties(&prop, device);
  if (e != cudaSuccess) {
    if (reason) *reason = std::string("cudaGetDeviceProperties: ") + cudaGetErrorString(e);
    return false;
  }
  e = cudaSetDevice(device);
  if (e == cudaSuccess) e = probe_kernel_image();
  if (e != cudaSuccess) {
    cudaGetLastError();
    if (reason)
      *reason = std::string(prop.name) + " (compute capability " + std::to_string(prop.major) +
                "." + std::to_string(prop.minor) + ") cannot run this build, made for CUDA " +
                "architectures " REYES_CUDA_ARCHITECTURES ": " + cudaGetErrorString(e);
    return false;
  }
  if (name) *name = prop.name;
  return true;
}

double measure_copy_bandwidth(size_t bytes, int repeats, int device) {
  std::lock_guard<std::mutex> lock(context_mutex());
  Context& c = context(device);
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

// The bands' counters in the frame's: each band runs the frame's geometry again (its counters
// are every band's), sampling counters add up (a band's filter rows' samples are tested once
// in it and again in the bands whose filter support reaches them).
void add_band(FrameResult& frame, const FrameResult& band) {
  for (int k : {kSamplesTested, kSamplesHit, kSamplesCovered, kResolveAmbiguous, kResolveMissed})
    frame.counters[k] += band.counters[k];
  frame.frame_ms += band.frame_ms;
  for (const auto& kv : band.stage_ms) frame.stage_ms[kv.first] += kv.second;
  frame.attempts += band.attempts;
  frame.capacities = band.capacities;
  ++frame.bands;
}

FrameResult run_frame(const FrameRequest& req) {
  std::lock_guard<std::mutex> lock(context_mutex());
  const HostScene& hs = *req.scene;
  Context& c = context(req.gpu.device);
  FrameParams p = hs.params;
  p.keep_winners = req.keep_stage_data ? 1 : 0;
  const int W = p.target.width, H = p.target.height, spp = p.target.sampler.spp();
  const uint32_t prim_count = uint32_t(hs.prims.size());
  set_device_memory_limit(req.gpu.max_device_memory);
  if (req.gpu.max_device_memory && device_bytes_held() > req.gpu.max_device_memory)
    release_arrays(c);
  const int channels = pixel_channel_count(p.moments != 0);
  start_capacities(c, hs, req.gpu);
  // Before anything is uploaded: a frame that cannot fit is refused with the device untouched.
  int band = band_rows_for(c, hs, p, req.gpu, W, H, spp);
  upload_scene(c, hs);

  FrameResult frame;
  bool first_band = true;
  int restarts = 0;
  QueueState qs;
  uint32_t sample_count = 0;
  for (int y0 = 0; y0 < H; y0 += band) {
    const FrameParams band_p = band_params(p, H, y0, band);
    const uint64_t samples64 = band_samples(band_p, W, spp);
    if (samples64 >= (1ull << 31))
      throw ResourceLimitExceeded("GPU frame: " + std::to_string(samples64) +
                                  " samples exceed the sample buffer's 2^31 limit; sample in "
                                  "bands (--gpu-band-rows) or use --backend cpu");
    sample_count = uint32_t(samples64);
    FrameResult r;
    r.channels = channels;
    try {
      for (int n = 1;; ++n) {
        if (n > 32) throw std::runtime_error("GPU frame: queues still overflow after 32 reruns");
        const unsigned long long ov = attempt(c, req, band_p, prim_count, sample_count, qs, r);
        if (!ov) break;
        // Never a silently incomplete image: grow what overflowed and render the band again.
        grow_overflowed(c.cap, ov);
        r.attempts = n + 1;
      }
    } catch (const DeviceMemoryRefused&) {
      // The queues or pools grew past the budget the band was sized for: start this band again
      // in shorter bands sized at the grown capacities (rows already filtered are final).
      if (p.keep_winners) throw;
      release_arrays(c, /*keep_image=*/true);
      const int shorter = std::min(band - 1, band_rows_for(c, hs, p, req.gpu, W, H, spp));
      upload_scene(c, hs);
      if (shorter < 1) throw;
      band = shorter;
      ++restarts;
      y0 -= band;  // the loop adds it back
      continue;
    }
    if (first_band)
      frame = std::move(r);
    else
      add_band(frame, r);
    first_band = false;
  }
  frame.band_restarts = restarts;
  // Every band filtered its rows of the one image; stage data come from whole frames only.
  download(c, req, qs, sample_count, size_t(W) * size_t(H), frame);
  return frame;
}

}  // namespace reyes::gpu::detail
