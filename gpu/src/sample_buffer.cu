// The sample buffer's per-frame setup: clearing the visibility keys, and the sample pattern
// (each sample's fixed-point position for the rasterizer's table, and its offset inside its
// pixel for the filter; for moving frames its time and lens position), a pure function of
// resolution, sampler and seed; of the target's window (a band) only, at frame positions.
#include "kernels.cuh"
#include "reyes/core/rasterize_moving.h"

namespace reyes::gpu::detail {

namespace {

constexpr int kThreads = 256;

__global__ void clear_samples(DeviceFrame f) {
  const unsigned stride = gridDim.x * blockDim.x;
  for (unsigned i = blockIdx.x * blockDim.x + threadIdx.x; i < f.sample_count; i += stride)
    f.keys[i] = kEmptyKey;
}

__global__ void sample_pattern(DeviceFrame f, int32_t* xy) {
  const int W = f.params.target.width, spp = f.params.target.sampler.spp();
  const unsigned stride = gridDim.x * blockDim.x;
  for (unsigned i = blockIdx.x * blockDim.x + threadIdx.x; i < f.sample_count; i += stride) {
    const unsigned pixel = i / unsigned(spp);
    const int s = int(i - pixel * unsigned(spp));
    const int x = int(pixel % unsigned(W)), y = f.params.target.row0 + int(pixel / unsigned(W));
    int32_t sx, sy;
    sample_position(f.params.target.sampler, x, y, s, sx, sy);
    xy[size_t(i) * 2] = sx;
    xy[size_t(i) * 2 + 1] = sy;
    f.offsets[size_t(i) * 2] = (unsigned char)(sx - x * kSubpixel);
    f.offsets[size_t(i) * 2 + 1] = (unsigned char)(sy - y * kSubpixel);
  }
}

// Moving frames: the time/lens pattern (time_lens_entry per tabulated entry) and, per pattern
// cell, which sample lies in each time stratum (the inverse of the time permutation), as the
// reference's time_lens_table and time_stratum_table.
__global__ void time_lens_pattern(DeviceFrame f, float* table, uint16_t* strata, uint32_t count) {
  const SamplerParams& sp = f.params.target.sampler;
  const int W = f.params.target.width;
  const unsigned stride = gridDim.x * blockDim.x;
  for (unsigned i = blockIdx.x * blockDim.x + threadIdx.x; i < count; i += stride) {
    const SampleTimeLens e = time_lens_entry(sp, W, i, f.params.target.row0);
    table[size_t(i) * 3 + 0] = e.time;
    table[size_t(i) * 3 + 1] = e.lens_x;
    table[size_t(i) * 3 + 2] = e.lens_y;
  }
  const unsigned spp = unsigned(sp.spp());
  for (unsigned cell = blockIdx.x * blockDim.x + threadIdx.x; cell < count / spp; cell += stride) {
    int px, py, s;
    time_lens_pixel(sp, W, uint64_t(cell) * spp, px, py, s, f.params.target.row0);
    for (unsigned k = 0; k < spp; ++k)
      strata[size_t(cell) * spp + time_stratum(sp, px, py, int(k))] = uint16_t(k);
  }
}

// Enough blocks to cover the buffer, at most 16 per multiprocessor (grid-stride loops).
unsigned stride_blocks(const DeviceFrame& f) {
  const unsigned want = (f.sample_count + kThreads - 1) / kThreads;
  const unsigned most = unsigned(f.multiprocessors) * 16u;
  const unsigned blocks = want < most ? want : most;
  return blocks ? blocks : 1;
}

}  // namespace

void launch_clear(const DeviceFrame& f, cudaStream_t stream) {
  clear_samples<<<stride_blocks(f), kThreads, 0, stream>>>(f);
  REYES_CUDA_CHECK(cudaGetLastError());
}

void launch_sample_pattern(const DeviceFrame& f, int32_t* xy, cudaStream_t stream) {
  sample_pattern<<<stride_blocks(f), kThreads, 0, stream>>>(f, xy);
  REYES_CUDA_CHECK(cudaGetLastError());
}

void launch_time_lens_pattern(const DeviceFrame& f, float* table, uint16_t* strata,
                              cudaStream_t stream) {
  const uint64_t n = window_time_lens_count(f.params.target);
  time_lens_pattern<<<stride_blocks(f), kThreads, 0, stream>>>(f, table, strata, uint32_t(n));
  REYES_CUDA_CHECK(cudaGetLastError());
}

namespace {
__global__ void injected_trap() {
  __trap();
}
}  // namespace

void launch_injected_trap(cudaStream_t stream) {
  injected_trap<<<1, 1, 0, stream>>>();
  REYES_CUDA_CHECK(cudaGetLastError());
}

// A kernel of this build, for the probe: its attributes exist only when the build has code
// for the device's architecture.
cudaError_t probe_kernel_image() {
  cudaFuncAttributes attr;
  return cudaFuncGetAttributes(&attr, clear_samples);
}

}  // namespace reyes::gpu::detail
