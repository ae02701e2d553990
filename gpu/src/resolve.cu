// Pass 2 of Sample (resolve): the colour, and the winner when stage data is kept, of every
// covered sample, from the micropolygon that holds its visibility key. The colour is the shared
// resolve_sample_color over the corner weights of the shared rasterizer; the GPU's own is how a
// sample finds its winner (a hash table, or re-rasterizing every micropolygon).
#include "kernels.cuh"
#include "sample.cuh"

namespace reyes::gpu::detail {

namespace {

constexpr int kThreads = 256;

// The shaded colour of grid g's vertex k, for resolve_sample_color.
struct GridColors {
  const float* Ci;
  unsigned vertex_offset;
  __device__ Vec3<float> operator()(uint32_t k) const {
    const unsigned o = vertex_offset + k;
    return Vec3<float>(__ldg(Ci + o * 3), __ldg(Ci + o * 3 + 1), __ldg(Ci + o * 3 + 2));
  }
};
__device__ __forceinline__ GridColors grid_colors(const DeviceFrame& f, const GridRecord& g) {
  return GridColors{f.Ci, g.vertex_offset};
}

__device__ __forceinline__ void write_sample_color(const DeviceFrame& f, uint32_t sample,
                                                   const Vec3<float>& color) {
  f.color[size_t(sample) * 3 + 0] = color.x;
  f.color[size_t(sample) * 3 + 1] = color.y;
  f.color[size_t(sample) * 3 + 2] = color.z;
}

// The earlier pass 2 for one grid: re-rasterize every micropolygon and write the colour where
// it holds the sample's key.
template <int K, bool Moving>
__device__ inline void resolve_grid(const DeviceFrame& f, const GridRecord& g, unsigned slot) {
  const unsigned mps = grid_micropolygon_count(g.nu, g.nv);
  const bool sides_one = (g.flags & kGridSidesOne) != 0;
  const bool flip = (g.flags & kGridFlipNormal) != 0;
  for (unsigned m = unsigned(lane_id()); m < mps; m += 32) {
    uint32_t idx[4];
    const uint32_t id = micropolygon_id(g.leaf_hash, m);
    auto visit = [&](uint32_t sample, float z, const float* w) {
      if (__ldcg(f.keys + sample) != (unsigned long long)visibility_key(z, id)) return;
      write_sample_color(f, sample, resolve_sample_color(idx, w, grid_colors(f, g)));
      if (f.params.keep_winners) {
        f.winner_slot[sample] = slot;
        f.winner_mp[sample] = m;
      }
    };
    if constexpr (Moving) {
      Vec3<float> P[4][K];
      micropolygon_key_corners<K>(f, g, m, P, idx);
      rasterize_moving_micropolygon<K>(f.params.target, f.params.camera, f.params.motion, P,
                                       sides_one, flip, visit);
    } else {
      RasterVertex<float> c[4];
      micropolygon_corners(f, g, m, c, idx);
      rasterize_micropolygon(f.params.target, c, sides_one, flip, visit);
    }
  }
}

// Pass 2 by re-rasterization (the earlier design, kept for comparison: --gpu-resolve raster):
// a warp per grid re-rasterizes every micropolygon.
template <int K, bool Moving>
__global__ void __launch_bounds__(kThreads) resolve_all(DeviceFrame f) {
  const unsigned count = min(load_relaxed(&f.q->grid_count), f.cap.grids);
  const unsigned warps = gridDim.x * blockDim.x / 32;
  for (unsigned w = (blockIdx.x * blockDim.x + threadIdx.x) / 32; w < count; w += warps) {
    const GridRecord g = f.grids[w];
    if (!g.culled) resolve_grid<K, Moving>(f, g, w);
  }
}

// ---- Pass 2 per sample --------------------------------------------------------------------
// A hash table from micropolygon id (the key's low word) to its (pool slot, mp index), built
// after visibility; then a thread per covered sample looks its winner up and recomputes that
// one micropolygon's coverage, depth and weights at the sample with the rasterizer's own code
// (rasterize_micropolygon_sample). 32-bit ids can collide: an id inserted by two micropolygons
// is marked ambiguous in the table and both (id, payload) pairs go to a list; a sample with an
// ambiguous id tests every listed candidate and takes the one that covers it at exactly the
// key's depth, as the re-rasterizing resolve did.

constexpr unsigned long long kEmptyEntry = ~0ull;
constexpr uint32_t kAmbiguous = 0xfffffffeu;

// Table size for this frame: the smallest power of two >= 2 x the micropolygons of sampled
// grids (at most mp_table_cap, which is >= 2 x the vertex capacity > 2 x any micropolygon count).
__device__ __forceinline__ uint32_t table_mask(const DeviceFrame& f) {
  const unsigned long long mps = load_relaxed(&f.counters[kMicropolygons]);
  uint32_t size = 1024;
  while (size < f.mp_table_cap && (unsigned long long)size < 2 * mps) size <<= 1;
  return size - 1;
}

__global__ void __launch_bounds__(kThreads) clear_table(DeviceFrame f) {
  const uint32_t n = table_mask(f) + 1;
  const unsigned stride = gridDim.x * blockDim.x;
  for (unsigned i = blockIdx.x * blockDim.x + threadIdx.x; i < n; i += stride)
    f.mp_table[i] = kEmptyEntry;
}

__device__ inline void table_insert(const DeviceFrame& f, uint32_t mask, uint32_t id,
                                    uint32_t payload) {
  const unsigned long long entry = (static_cast<unsigned long long>(id) << 32) | payload;
  uint32_t h = hash_u32(id) & mask;
  for (uint32_t probe = 0;; ++probe) {
    if (probe > mask) {  // not reached: the table has 2x the entries it gets
      atomicAdd(&f.counters[kResolveMissed], 1ull);
      return;
    }
    const unsigned long long prev = atomicCAS(f.mp_table + h, kEmptyEntry, entry);
    if (prev == kEmptyEntry) return;
    if (uint32_t(prev >> 32) == id) {
      // Same id, another micropolygon: mark the entry ambiguous (kAmbiguous is above every
      // payload, so atomicMax does it whatever the order) and list this micropolygon, and
      // the first one when this thread is the one that found it.
      const unsigned long long old =
          atomicMax(f.mp_table + h, (static_cast<unsigned long long>(id) << 32) | kAmbiguous);
      const uint32_t old_payload = uint32_t(old);
      const unsigned n = old_payload == kAmbiguous ? 1u : 2u;
      const unsigned base = atomicAdd(&f.q->collision_count, n);
      if (base + n > f.cap.collisions) {
        set_overflow(f, kOverflowCollisions);
        return;
      }
      f.collisions[base] = make_uint2(id, payload);
      if (n == 2) f.collisions[base + 1] = make_uint2(id, old_payload);
      return;
    }
    h = (h + 1) & mask;
  }
}

// A warp per grid, lanes over micropolygons (every micropolygon of a sampled grid). After an
// overflow the frame is rendered again and some pool slots were never written: nothing to do.
__global__ void __launch_bounds__(kThreads) build_table(DeviceFrame f) {
  if (overflowed(f)) return;
  const uint32_t mask = table_mask(f);
  const unsigned count = min(load_relaxed(&f.q->grid_count), f.cap.grids);
  const unsigned warps = gridDim.x * blockDim.x / 32;
  for (unsigned w = (blockIdx.x * blockDim.x + threadIdx.x) / 32; w < count; w += warps) {
    const GridRecord g = f.grids[w];
    if (g.culled) continue;
    const unsigned mps = unsigned(g.nu) * unsigned(g.nv);
    for (unsigned m = unsigned(lane_id()); m < mps; m += 32)
      table_insert(f, mask, micropolygon_id(g.leaf_hash, m), (w << 8) | m);
  }
}

// Writes the sample's colour (and winner) when micropolygon m of pool slot `slot` covers it at
// exactly the key's depth; as the re-rasterizing resolve, the last triangle that does wins.
// Sample s of pixel (px, py) sits at fixed-point (sx, sy).
template <int K, bool Moving>
__device__ inline bool resolve_candidate(const DeviceFrame& f, uint32_t sample,
                                         unsigned long long key, unsigned slot, unsigned m, int px,
                                         int py, int s, int32_t sx, int32_t sy) {
  const GridRecord g = f.grids[slot];
  if (g.culled || m >= unsigned(g.nu) * unsigned(g.nv)) return false;
  uint32_t idx[4];
  const bool sides_one = (g.flags & kGridSidesOne) != 0;
  const bool flip = (g.flags & kGridFlipNormal) != 0;
  const uint32_t id = uint32_t(key);
  float wk[4];
  bool hit = false;
  auto visit = [&](float z, const float* w) {
    if ((unsigned long long)visibility_key(z, id) != key) return;
    for (int q = 0; q < 4; ++q) wk[q] = w[q];
    hit = true;
  };
  if constexpr (Moving) {
    Vec3<float> P[4][K];
    micropolygon_key_corners<K>(f, g, m, P, idx);
    rasterize_moving_sample<K>(f.params.target, f.params.camera, f.params.motion, P, sides_one,
                               flip, px, py, s, sx, sy, visit);
  } else {
    RasterVertex<float> c[4];
    micropolygon_corners(f, g, m, c, idx);
    rasterize_micropolygon_sample(f.params.target, c, sides_one, flip, px, py, sx, sy, visit);
  }
  if (!hit) return false;
  write_sample_color(f, sample, resolve_sample_color(idx, wk, grid_colors(f, g)));
  if (f.params.keep_winners) {
    f.winner_slot[sample] = slot;
    f.winner_mp[sample] = m;
  }
  return true;
}

template <int K, bool Moving>
__global__ void __launch_bounds__(kThreads) resolve_samples(DeviceFrame f) {
  if (overflowed(f)) return;  // the frame is rendered again
  const uint32_t mask = table_mask(f);
  const int W = f.params.target.width, spp = f.params.target.sampler.spp();
  const unsigned ncoll = min(load_relaxed(&f.q->collision_count), f.cap.collisions);
  const unsigned stride = gridDim.x * blockDim.x;
  for (unsigned i = blockIdx.x * blockDim.x + threadIdx.x; i < f.sample_count; i += stride) {
    const unsigned long long key = f.keys[i];
    if (key == kEmptyKey) continue;
    const uint32_t id = uint32_t(key);
    uint32_t h = hash_u32(id) & mask;
    unsigned long long e = kEmptyEntry;
    for (uint32_t probe = 0; probe <= mask; ++probe) {
      e = f.mp_table[h];
      if (e == kEmptyEntry || uint32_t(e >> 32) == id) break;
      h = (h + 1) & mask;
    }
    if (e != kEmptyEntry && uint32_t(e >> 32) != id) e = kEmptyEntry;
    if (e == kEmptyEntry) {  // not reached: every sampled micropolygon is in the table
      atomicAdd(&f.counters[kResolveMissed], 1ull);
      continue;
    }
    const unsigned pixel = i / unsigned(spp);
    const int s = int(i - pixel * unsigned(spp));
    const int x = int(pixel % unsigned(W)), y = f.params.target.row0 + int(pixel / unsigned(W));
    int32_t sx, sy;
    window_sample_position(f.params.target, i, x, y, s, sx, sy);
    const uint32_t payload = uint32_t(e);
    bool found = false;
    if (payload != kAmbiguous) {
      found =
          resolve_candidate<K, Moving>(f, i, key, payload >> 8, payload & 0xffu, x, y, s, sx, sy);
    } else {
      atomicAdd(&f.counters[kResolveAmbiguous], 1ull);
      for (unsigned k = 0; k < ncoll; ++k) {
        const uint2 cand = f.collisions[k];
        if (cand.x == id)
          found |=
              resolve_candidate<K, Moving>(f, i, key, cand.y >> 8, cand.y & 0xffu, x, y, s, sx, sy);
      }
    }
    if (!found) atomicAdd(&f.counters[kResolveMissed], 1ull);
  }
}

template <int K, bool Moving>
void launch_resolve_keyed(const DeviceFrame& f, GpuResolve choice, cudaStream_t stream) {
  const int sms = f.multiprocessors;
  // The table packs (pool slot << 8 | mp index) into 32 bits below two markers: grids of more
  // than 256 micropolygons or more than 2^24 - 2 pool slots take the re-rasterizing resolve.
  const bool packable = f.params.split.grid_size <= 256 && f.cap.grids <= (1u << 24) - 2;
  if (!packable || choice == GpuResolve::kRaster) {
    int per_sm = 0;
    REYES_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, resolve_all<K, Moving>,
                                                                   kThreads, 0));
    resolve_all<K, Moving><<<per_sm * sms, kThreads, 0, stream>>>(f);
    REYES_CUDA_CHECK(cudaGetLastError());
    return;
  }
  clear_table<<<unsigned(sms) * 8u, kThreads, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
  int per_sm = 0;
  REYES_CUDA_CHECK(
      cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, build_table, kThreads, 0));
  build_table<<<per_sm * sms, kThreads, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
  unsigned blocks = (f.sample_count + kThreads - 1) / kThreads;
  const unsigned most = unsigned(sms) * 64u;
  blocks = blocks < most ? blocks : most;
  resolve_samples<K, Moving><<<blocks ? blocks : 1, kThreads, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
}

}  // namespace

void launch_resolve(const DeviceFrame& f, GpuResolve choice, cudaStream_t stream) {
  if (!f.params.moving) return launch_resolve_keyed<1, false>(f, choice, stream);
  switch (f.params.motion_slots) {
    case 1:
      return launch_resolve_keyed<1, true>(f, choice, stream);
    case 2:
      return launch_resolve_keyed<2, true>(f, choice, stream);
    default:
      return launch_resolve_keyed<4, true>(f, choice, stream);
  }
}

}  // namespace reyes::gpu::detail
