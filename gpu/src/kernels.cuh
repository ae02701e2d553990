// Launchers of the frame's kernels (internal; included by .cu files only). Each launcher takes
// the GPU setting that picks its variant; none reads the environment.
#pragma once

#include "device_frame.cuh"

namespace reyes::gpu::detail {

// megakernel.cu: the persistent schedule. `min_blocks` (1, 2 or 4) is the __launch_bounds__
// variant; all its blocks must be resident (workers wait on each other). The frame's motion key
// slots and whether it samples in 3D pick the stage variants (moving frames: min_blocks 1).
// megakernel_blocks: the occupancy API's resident blocks x multiprocessors.
int megakernel_blocks(int device, int min_blocks, int slots, bool moving);
int megakernel_warps_per_block();
void launch_megakernel(const DeviceFrame& f, int min_blocks, cudaStream_t stream);

// multipass.cu: the kernel-per-stage baseline. Runs split levels until none is left (reads each
// level's size back), then dice/shade, then sample. Returns the number of split levels.
int run_multipass(const DeviceFrame& f, int device, cudaStream_t stream, float* split_ms,
                  float* dice_ms, float* sample_ms);

// sample_buffer.cu: the key clear, the sample pattern and the injected trap.
void launch_clear(const DeviceFrame& f, cudaStream_t stream);
void launch_sample_pattern(const DeviceFrame& f, int32_t* xy, cudaStream_t stream);
void launch_time_lens_pattern(const DeviceFrame& f, float* table, uint16_t* strata,
                              cudaStream_t stream);
cudaError_t probe_kernel_image();  // cudaSuccess when this build has code for the device
// Testing (GpuSettings::inject_trap): one thread that traps, a launch failure on demand.
void launch_injected_trap(cudaStream_t stream);

// resolve.cu: pass 2 of Sample. filter.cu: the pixel filter.
void launch_resolve(const DeviceFrame& f, GpuResolve choice, cudaStream_t stream);
void launch_filter(const DeviceFrame& f, GpuFilter choice, cudaStream_t stream);

}  // namespace reyes::gpu::detail
