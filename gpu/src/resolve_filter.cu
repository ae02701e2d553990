// The frame's fixed phases around the schedule: clearing the sample buffer (and tabulating
// each sample's offset inside its pixel for the filter), the resolve pass (colours and
// winners where a micropolygon holds the visibility key) and the pixel filter. The filter
// mirrors filter_samples() in reference/src/pipeline/filter_stage.cpp: same loop order, the
// same weight table (computed on the host by filter_weight), sums in double, so the image
// equals the CPU filter of the same samples (up to powf where Exposure gamma != 1).
#include <cfloat>
#include <cstdlib>
#include <cstring>

#include "megakernel.h"
#include "procedures.cuh"

namespace reyes::gpu::detail {

namespace {

constexpr int kThreads = 256;

__global__ void clear_samples(DeviceFrame f) {
  const unsigned stride = gridDim.x * blockDim.x;
  for (unsigned i = blockIdx.x * blockDim.x + threadIdx.x; i < f.sample_count; i += stride)
    f.keys[i] = kEmptyKey;
}

// The frame's sample pattern: fixed-point positions (the rasterizer's optional table) and the
// offsets inside each pixel (the filter's). A pure function of resolution, sampler and seed,
// so it is computed when those change, not every frame.
__global__ void sample_pattern(DeviceFrame f, int32_t* xy) {
  const int W = f.params.target.width, spp = f.params.target.sampler.spp();
  const unsigned stride = gridDim.x * blockDim.x;
  for (unsigned i = blockIdx.x * blockDim.x + threadIdx.x; i < f.sample_count; i += stride) {
    const unsigned pixel = i / unsigned(spp);
    const int s = int(i - pixel * unsigned(spp));
    const int x = int(pixel % unsigned(W)), y = int(pixel / unsigned(W));
    int32_t sx, sy;
    sample_position(f.params.target.sampler, x, y, s, sx, sy);
    xy[size_t(i) * 2] = sx;
    xy[size_t(i) * 2 + 1] = sy;
    f.offsets[size_t(i) * 2] = (unsigned char)(sx - x * kSubpixel);
    f.offsets[size_t(i) * 2 + 1] = (unsigned char)(sy - y * kSubpixel);
  }
}

// Pass 2 by re-rasterization (the previous design, kept for comparison:
// REYES_GPU_RESOLVE=raster): a warp per grid re-rasterizes every micropolygon.
__global__ void __launch_bounds__(kThreads) resolve_all(DeviceFrame f) {
  const unsigned count = min(load_relaxed(&f.q->grid_count), f.cap.grids);
  const unsigned warps = gridDim.x * blockDim.x / 32;
  for (unsigned w = (blockIdx.x * blockDim.x + threadIdx.x) / 32; w < count; w += warps) {
    const GridRecord g = f.grids[w];
    if (!g.culled) resolve_grid(f, g, w);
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

__device__ __forceinline__ uint32_t table_hash(uint32_t id) {
  id ^= id >> 16;
  id *= 0x7feb352du;
  id ^= id >> 15;
  id *= 0x846ca68bu;
  id ^= id >> 16;
  return id;
}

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
  uint32_t h = table_hash(id) & mask;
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
__device__ inline bool resolve_candidate(const DeviceFrame& f, uint32_t sample,
                                         unsigned long long key, unsigned slot, unsigned m,
                                         int64_t px, int64_t py, int32_t sx, int32_t sy) {
  const GridRecord g = f.grids[slot];
  if (g.culled || m >= unsigned(g.nu) * unsigned(g.nv)) return false;
  RasterVertex<float> c[4];
  unsigned idx[4];
  micropolygon_corners(f, g, m, c, idx);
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
  rasterize_micropolygon_sample(f.params.target, c, sides_one, flip, px, py, sx, sy, visit);
  if (!hit) return false;
  Vec3<float> color;
  for (int q = 0; q < 4; ++q) {
    const unsigned o = g.vertex_offset + idx[q];
    color += Vec3<float>(__ldg(f.Ci + o * 3), __ldg(f.Ci + o * 3 + 1), __ldg(f.Ci + o * 3 + 2)) *
             wk[q];
  }
  f.color[size_t(sample) * 3 + 0] = color.x;
  f.color[size_t(sample) * 3 + 1] = color.y;
  f.color[size_t(sample) * 3 + 2] = color.z;
  if (f.params.keep_winners) {
    f.winner_slot[sample] = slot;
    f.winner_mp[sample] = m;
  }
  return true;
}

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
    uint32_t h = table_hash(id) & mask;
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
    const int x = int(pixel % unsigned(W)), y = int(pixel / unsigned(W));
    int32_t sx, sy;
    if (f.params.target.sample_xy) {
      sx = f.params.target.sample_xy[size_t(i) * 2];
      sy = f.params.target.sample_xy[size_t(i) * 2 + 1];
    } else {
      sample_position(f.params.target.sampler, x, y, s, sx, sy);
    }
    const uint32_t payload = uint32_t(e);
    bool found = false;
    if (payload != kAmbiguous) {
      found = resolve_candidate(f, i, key, payload >> 8, payload & 0xffu, x, y, sx, sy);
    } else {
      atomicAdd(&f.counters[kResolveAmbiguous], 1ull);
      for (unsigned k = 0; k < ncoll; ++k) {
        const uint2 cand = f.collisions[k];
        if (cand.x == id)
          found |= resolve_candidate(f, i, key, cand.y >> 8, cand.y & 0xffu, x, y, sx, sy);
      }
    }
    if (!found) atomicAdd(&f.counters[kResolveMissed], 1ull);
  }
}

// The end of one pixel's filter, shared by both filter kernels: normalize, exposure, Z (nearest
// covered sample of the pixel) and the moments; returns the pixel's covered samples.
__device__ inline unsigned finish_pixel(const DeviceFrame& f, int x, int y, double wsum,
                                        const double acc[4]) {
  const int W = f.params.target.width, spp = f.params.target.sampler.spp();
  unsigned covered_here = 0;
  const int nc = f.params.moments ? 12 : 5;
  float* px = f.image + (size_t(y) * W + x) * size_t(nc);
  float out[4];
  for (int c = 0; c < 4; ++c) out[c] = wsum > 0 ? float(acc[c] / wsum) : 0.0f;
  const float gain = f.params.exposure_gain, gamma = f.params.exposure_gamma;
  for (int c = 0; c < 3; ++c) {
    float v = out[c] * gain;
    if (gamma != 1.0f) v = v > 0 ? powf(v, 1.0f / gamma) : 0.0f;
    out[c] = v;
  }
  for (int c = 0; c < 4; ++c) px[c] = out[c];
  float zmin = FLT_MAX;
  double sum[3] = {0, 0, 0}, sumsq[3] = {0, 0, 0};
  for (int s = 0; s < spp; ++s) {
    const size_t si = (size_t(y) * W + x) * spp + s;
    const unsigned long long key = f.keys[si];
    const bool covered = key != kEmptyKey;
    covered_here += covered ? 1u : 0u;
    const float d = covered ? key_depth(key) : 0.0f;
    if (covered && d < zmin) zmin = d;
    if (f.params.moments) {
      for (int c = 0; c < 3; ++c) {
        const double v = covered ? double(f.color[si * 3 + c]) : 0.0;
        sum[c] += v;
        sumsq[c] += v * v;
      }
    }
  }
  px[4] = zmin;
  if (f.params.moments) {
    for (int c = 0; c < 3; ++c) {
      px[5 + 2 * c] = float(sum[c]);
      px[6 + 2 * c] = float(sumsq[c]);
    }
    px[11] = float(spp);
  }
  return covered_here;
}

// A thread per pixel reading the sample buffer directly (the fallback when a tile's samples
// do not fit the tiled filter's shared memory).
__global__ void __launch_bounds__(kThreads) filter_pixels(DeviceFrame f) {
  const int W = f.params.target.width, H = f.params.target.height;
  const int spp = f.params.target.sampler.spp();
  const int x = int(blockIdx.x * blockDim.x + threadIdx.x), y = int(blockIdx.y);
  unsigned covered_here = 0;
  if (x < W) {
    const int rx = f.params.filter_rx, ry = f.params.filter_ry;
    const int tx = f.params.filter_tx, ty = f.params.filter_ty, table_w = 2 * tx + 1;
    double wsum = 0, acc[4] = {0, 0, 0, 0};
    for (int ny = y - ry; ny <= y + ry; ++ny) {
      if (ny < 0 || ny >= H) continue;
      for (int nx = x - rx; nx <= x + rx; ++nx) {
        if (nx < 0 || nx >= W) continue;
        for (int s = 0; s < spp; ++s) {
          const size_t si = (size_t(ny) * W + nx) * spp + s;
          // Offset from this pixel's centre in whole 1/256 px, looked up in the reference's
          // own weight table: the same weights as filter_samples(), bit for bit.
          const int ix = (nx - x) * kSubpixel + int(f.offsets[si * 2]) - kSubpixel / 2;
          const int iy = (ny - y) * kSubpixel + int(f.offsets[si * 2 + 1]) - kSubpixel / 2;
          if (ix < -tx || ix > tx || iy < -ty || iy > ty) continue;
          const float w = __ldg(f.filter_table + (iy + ty) * table_w + (ix + tx));
          if (w == 0.0f) continue;
          wsum += w;
          if (f.keys[si] == kEmptyKey) continue;
          acc[0] += double(w) * f.color[si * 3];
          acc[1] += double(w) * f.color[si * 3 + 1];
          acc[2] += double(w) * f.color[si * 3 + 2];
          acc[3] += w;
        }
      }
    }
    covered_here = finish_pixel(f, x, y, wsum, acc);
  }
  warp_count(f, kSamplesCovered, covered_here);
}

// The tiled filter: a block per 32 x 8 pixel tile. The tile's samples and its apron (rx, ry
// pixels each side) are staged in shared memory first, one word per sample (x offset, y offset,
// covered bit), laid out sample-major ([s][tile pixel]) so a warp's 32 pixels read 32
// consecutive words; then each thread runs filter_pixels' loops in the same order with the
// same operations (so the same doubles), reading colours from the buffer only for covered
// samples of non-zero weight.
constexpr int kTileW = 32, kTileH = 8;
constexpr uint32_t kCoveredBit = 1u << 16;

__host__ __device__ inline size_t filter_tile_words(int rx, int ry, int spp) {
  return size_t(kTileW + 2 * rx) * size_t(kTileH + 2 * ry) * size_t(spp);
}

__global__ void __launch_bounds__(kTileW * kTileH) filter_tiles(DeviceFrame f) {
  extern __shared__ uint32_t tile[];
  const int W = f.params.target.width, H = f.params.target.height;
  const int spp = f.params.target.sampler.spp();
  const int rx = f.params.filter_rx, ry = f.params.filter_ry;
  const int TW = kTileW + 2 * rx, TH = kTileH + 2 * ry, TP = TW * TH;
  const int x0 = int(blockIdx.x) * kTileW - rx, y0 = int(blockIdx.y) * kTileH - ry;
  const int tid = int(threadIdx.y) * kTileW + int(threadIdx.x);
  const int n = TP * spp;
  for (int k = tid; k < n; k += kTileW * kTileH) {
    const int p = k / spp, s = k - p * spp;
    const int gx = x0 + p % TW, gy = y0 + p / TW;
    uint32_t word = 0;
    if (gx >= 0 && gx < W && gy >= 0 && gy < H) {
      const size_t si = (size_t(gy) * W + gx) * spp + s;
      const uchar2 o = *reinterpret_cast<const uchar2*>(f.offsets + si * 2);
      word = uint32_t(o.x) | (uint32_t(o.y) << 8) | (f.keys[si] != kEmptyKey ? kCoveredBit : 0u);
    }
    tile[s * TP + p] = word;
  }
  __syncthreads();
  const int x = int(blockIdx.x) * kTileW + int(threadIdx.x);
  const int y = int(blockIdx.y) * kTileH + int(threadIdx.y);
  unsigned covered_here = 0;
  if (x < W && y < H) {
    const int tx = f.params.filter_tx, ty = f.params.filter_ty, table_w = 2 * tx + 1;
    double wsum = 0, acc[4] = {0, 0, 0, 0};
    for (int ny = y - ry; ny <= y + ry; ++ny) {
      if (ny < 0 || ny >= H) continue;
      for (int nx = x - rx; nx <= x + rx; ++nx) {
        if (nx < 0 || nx >= W) continue;
        const int p = (ny - y0) * TW + (nx - x0);
        for (int s = 0; s < spp; ++s) {
          const uint32_t word = tile[s * TP + p];
          const int ix = (nx - x) * kSubpixel + int(word & 0xffu) - kSubpixel / 2;
          const int iy = (ny - y) * kSubpixel + int((word >> 8) & 0xffu) - kSubpixel / 2;
          if (ix < -tx || ix > tx || iy < -ty || iy > ty) continue;
          const float w = __ldg(f.filter_table + (iy + ty) * table_w + (ix + tx));
          if (w == 0.0f) continue;
          wsum += w;
          if (!(word & kCoveredBit)) continue;
          const size_t si = (size_t(ny) * W + nx) * spp + s;
          acc[0] += double(w) * f.color[si * 3];
          acc[1] += double(w) * f.color[si * 3 + 1];
          acc[2] += double(w) * f.color[si * 3 + 2];
          acc[3] += w;
        }
      }
    }
    covered_here = finish_pixel(f, x, y, wsum, acc);
  }
  warp_count(f, kSamplesCovered, covered_here);
}

}  // namespace

void launch_clear(const DeviceFrame& f, cudaStream_t stream) {
  unsigned blocks = (f.sample_count + kThreads - 1) / kThreads;
  blocks = blocks < 132u * 16u ? blocks : 132u * 16u;
  clear_samples<<<blocks ? blocks : 1, kThreads, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
}

void launch_sample_pattern(const DeviceFrame& f, int32_t* xy, cudaStream_t stream) {
  unsigned blocks = (f.sample_count + kThreads - 1) / kThreads;
  blocks = blocks < 132u * 16u ? blocks : 132u * 16u;
  sample_pattern<<<blocks ? blocks : 1, kThreads, 0, stream>>>(f, xy);
  REYES_CUDA_CHECK(cudaGetLastError());
}

void launch_resolve(const DeviceFrame& f, int device, cudaStream_t stream) {
  int sms = 0;
  REYES_CUDA_CHECK(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device));
  const char* env = std::getenv("REYES_GPU_RESOLVE");
  // The table packs (pool slot << 8 | mp index) into 32 bits below two markers: grids of more
  // than 256 micropolygons or more than 2^24 - 2 pool slots take the re-rasterizing resolve.
  const bool packable = f.params.split.grid_size <= 256 && f.cap.grids <= (1u << 24) - 2;
  if (!packable || (env && std::strcmp(env, "raster") == 0)) {
    int per_sm = 0;
    REYES_CUDA_CHECK(
        cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, resolve_all, kThreads, 0));
    resolve_all<<<per_sm * sms, kThreads, 0, stream>>>(f);
    REYES_CUDA_CHECK(cudaGetLastError());
    return;
  }
  clear_table<<<unsigned(sms) * 8u, kThreads, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
  int per_sm = 0;
  REYES_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, build_table, kThreads, 0));
  build_table<<<per_sm * sms, kThreads, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
  unsigned blocks = (f.sample_count + kThreads - 1) / kThreads;
  const unsigned most = unsigned(sms) * 64u;
  blocks = blocks < most ? blocks : most;
  resolve_samples<<<blocks ? blocks : 1, kThreads, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
}

void launch_filter(const DeviceFrame& f, cudaStream_t stream) {
  const int W = f.params.target.width, H = f.params.target.height;
  const size_t bytes =
      filter_tile_words(f.params.filter_rx, f.params.filter_ry, f.params.target.sampler.spp()) * 4;
  const char* env = std::getenv("REYES_GPU_FILTER");
  if (bytes <= 48 * 1024 && !(env && std::strcmp(env, "direct") == 0)) {
    dim3 block(kTileW, kTileH);
    dim3 grid(unsigned((W + kTileW - 1) / kTileW), unsigned((H + kTileH - 1) / kTileH));
    filter_tiles<<<grid, block, bytes, stream>>>(f);
    REYES_CUDA_CHECK(cudaGetLastError());
    return;
  }
  dim3 block(kThreads, 1);
  dim3 grid(unsigned((W + kThreads - 1) / kThreads), unsigned(H));
  filter_pixels<<<grid, block, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
}

}  // namespace reyes::gpu::detail
