// The pixel filter on the device. Each pixel is the shared filter_pixel + finish_pixel
// (reyes/core/pixel_pipeline.h) over the frame layer's filter table, so the image equals the
// CPU filter of the same samples bit for bit; the GPU's own is how a thread reads the samples:
// staged per tile in shared memory (tiled), or straight from the buffer (direct).
#include "kernels.cuh"
#include "reyes/core/pixel_pipeline.h"

namespace reyes::gpu::detail {

namespace {

constexpr int kThreads = 256;

__device__ __forceinline__ FilterTableView filter_table(const DeviceFrame& f) {
  return FilterTableView{f.filter_table, f.params.filter_tx, f.params.filter_ty, f.params.filter_rx,
                         f.params.filter_ry};
}

// The sample buffer read directly: offsets inside the pixel, coverage and depth from the
// key, colour; the buffer holds frame rows from row0 (a band's window). (Pointers by value: a
// reference to the kernel parameter could force a copy of the whole DeviceFrame to local
// memory.)
struct BufferSamples {
  const unsigned long long* keys;
  const float* color_buffer;
  const unsigned char* offsets;
  int width, spp, row0;
  __device__ size_t index(int px, int py, int s) const {
    return (size_t(py - row0) * size_t(width) + size_t(px)) * size_t(spp) + size_t(s);
  }
  __device__ void offset(int px, int py, int s, int& ox, int& oy, bool& is_covered) const {
    const size_t si = index(px, py, s);
    ox = int(offsets[si * 2]);
    oy = int(offsets[si * 2 + 1]);
    is_covered = keys[si] != kEmptyKey;
  }
  __device__ bool coverage(int px, int py, int s, float& depth) const {
    const unsigned long long key = keys[index(px, py, s)];
    if (key == kEmptyKey) return false;
    depth = key_depth(key);
    return true;
  }
  __device__ void color(int px, int py, int s, float rgb[3]) const {
    const float* c = color_buffer + index(px, py, s) * 3;
    rgb[0] = c[0], rgb[1] = c[1], rgb[2] = c[2];
  }
};

__device__ __forceinline__ BufferSamples buffer_samples(const DeviceFrame& f) {
  return BufferSamples{f.keys,
                       f.color,
                       f.offsets,
                       f.params.target.width,
                       f.params.target.sampler.spp(),
                       f.params.target.row0};
}

__device__ __forceinline__ unsigned write_pixel(const DeviceFrame& f, int x, int y,
                                                const PixelSums& sums) {
  const int nc = pixel_channel_count(f.params.moments != 0);
  return finish_pixel(
      sums, x, y, f.params.target.sampler.spp(), f.params.exposure_gain, f.params.exposure_gamma,
      f.params.moments != 0, buffer_samples(f),
      f.image + (size_t(y) * size_t(f.params.target.width) + size_t(x)) * size_t(nc));
}

// A thread per pixel reading the sample buffer directly (--gpu-filter direct, and the fallback
// when a tile's samples do not fit the tiled filter's shared memory).
__global__ void __launch_bounds__(kThreads) filter_pixels(DeviceFrame f) {
  const int W = f.params.target.width, H = f.params.target.height;
  const int x = int(blockIdx.x * blockDim.x + threadIdx.x);
  const int y = f.params.band_row0 + int(blockIdx.y);
  unsigned covered_here = 0;
  if (x < W) {
    const PixelSums sums =
        filter_pixel(filter_table(f), x, y, W, H, f.params.target.sampler.spp(), buffer_samples(f));
    covered_here = write_pixel(f, x, y, sums);
  }
  warp_count(f, kSamplesCovered, covered_here);
}

// The tiled filter: a block per 32 x 8 pixel tile. The tile's samples and its apron (rx, ry
// pixels each side) are staged in shared memory first, one word per sample (x offset, y offset,
// covered bit), laid out sample-major ([s][tile pixel]) so a warp's 32 pixels read 32
// consecutive words; colours come from the buffer only for covered samples of non-zero weight.
constexpr int kTileW = 32, kTileH = 8;
constexpr uint32_t kCoveredBit = 1u << 16;

__host__ __device__ inline size_t filter_tile_words(int rx, int ry, int spp) {
  return size_t(kTileW + 2 * rx) * size_t(kTileH + 2 * ry) * size_t(spp);
}

struct TileSamples {
  const uint32_t* tile;
  BufferSamples buffer;
  int x0, y0, TW, TP;
  __device__ void offset(int px, int py, int s, int& ox, int& oy, bool& covered) const {
    const uint32_t word = tile[s * TP + (py - y0) * TW + (px - x0)];
    ox = int(word & 0xffu);
    oy = int((word >> 8) & 0xffu);
    covered = (word & kCoveredBit) != 0;
  }
  __device__ void color(int px, int py, int s, float rgb[3]) const { buffer.color(px, py, s, rgb); }
};

__global__ void __launch_bounds__(kTileW* kTileH) filter_tiles(DeviceFrame f) {
  extern __shared__ uint32_t tile[];
  const int W = f.params.target.width, H = f.params.target.height;
  const int spp = f.params.target.sampler.spp();
  const int rx = f.params.filter_rx, ry = f.params.filter_ry;
  const int TW = kTileW + 2 * rx, TH = kTileH + 2 * ry, TP = TW * TH;
  const int band0 = f.params.band_row0, band1 = band0 + f.params.band_rows;
  const int x0 = int(blockIdx.x) * kTileW - rx, y0 = band0 + int(blockIdx.y) * kTileH - ry;
  // The rows the buffer holds (the band's filter support lies inside them).
  const int buffer0 = f.params.target.row0, buffer1 = window_end(f.params.target);
  const int tid = int(threadIdx.y) * kTileW + int(threadIdx.x);
  const int n = TP * spp;
  for (int k = tid; k < n; k += kTileW * kTileH) {
    const int p = k / spp, s = k - p * spp;
    const int gx = x0 + p % TW, gy = y0 + p / TW;
    uint32_t word = 0;
    if (gx >= 0 && gx < W && gy >= buffer0 && gy < buffer1) {
      const size_t si = (size_t(gy - buffer0) * W + gx) * spp + s;
      const uchar2 o = *reinterpret_cast<const uchar2*>(f.offsets + si * 2);
      word = uint32_t(o.x) | (uint32_t(o.y) << 8) | (f.keys[si] != kEmptyKey ? kCoveredBit : 0u);
    }
    tile[s * TP + p] = word;
  }
  __syncthreads();
  const int x = int(blockIdx.x) * kTileW + int(threadIdx.x);
  const int y = band0 + int(blockIdx.y) * kTileH + int(threadIdx.y);
  unsigned covered_here = 0;
  if (x < W && y < band1) {
    const TileSamples samples{tile, buffer_samples(f), x0, y0, TW, TP};
    covered_here = write_pixel(f, x, y, filter_pixel(filter_table(f), x, y, W, H, spp, samples));
  }
  warp_count(f, kSamplesCovered, covered_here);
}

}  // namespace

void launch_filter(const DeviceFrame& f, GpuFilter choice, cudaStream_t stream) {
  const int W = f.params.target.width, H = f.params.band_rows;
  const size_t bytes =
      filter_tile_words(f.params.filter_rx, f.params.filter_ry, f.params.target.sampler.spp()) * 4;
  if (bytes <= 48 * 1024 && choice == GpuFilter::kTiled) {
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
