// The frame's fixed phases around the schedule: clearing the sample buffer (and tabulating
// each sample's offset inside its pixel for the filter), the resolve pass (colours and
// winners where a micropolygon holds the visibility key) and the pixel filter. The filter
// mirrors filter_samples() in reference/src/pipeline/filter_stage.cpp: same loop order, the
// same weight table (computed on the host by filter_weight), sums in double, so the image
// equals the CPU filter of the same samples (up to powf where Exposure gamma != 1).
#include <cfloat>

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

__global__ void __launch_bounds__(kThreads) resolve_all(DeviceFrame f) {
  const unsigned count = min(load_relaxed(&f.q->grid_count), f.cap.grids);
  const unsigned warps = gridDim.x * blockDim.x / 32;
  for (unsigned w = (blockIdx.x * blockDim.x + threadIdx.x) / 32; w < count; w += warps) {
    const GridRecord g = f.grids[w];
    if (!g.culled) resolve_grid(f, g, w);
  }
}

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
  int per_sm = 0, sms = 0;
  REYES_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, resolve_all, kThreads, 0));
  REYES_CUDA_CHECK(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device));
  resolve_all<<<per_sm * sms, kThreads, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
}

void launch_filter(const DeviceFrame& f, cudaStream_t stream) {
  dim3 block(kThreads, 1);
  dim3 grid(unsigned((f.params.target.width + kThreads - 1) / kThreads),
            unsigned(f.params.target.height));
  filter_pixels<<<grid, block, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
}

}  // namespace reyes::gpu::detail
