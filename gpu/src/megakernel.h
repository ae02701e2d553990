// Launchers of the frame's kernels (internal; included by .cu files only).
#pragma once

#include "device_frame.cuh"

namespace reyes::gpu::detail {

// megakernel.cu: the persistent schedule.
int megakernel_blocks(int device);  // resident blocks (occupancy API x multiprocessors)
int megakernel_warps_per_block();
void launch_megakernel(const DeviceFrame& f, int blocks, cudaStream_t stream);

// multipass.cu: the kernel-per-stage baseline. Runs split levels until none is left (reads each
// level's size back), then dice/shade, then sample. Returns the number of split levels.
int run_multipass(const DeviceFrame& f, int device, cudaStream_t stream, float* split_ms,
                  float* dice_ms, float* sample_ms);

// resolve_filter.cu: the sample buffer clear (and sample offsets), pass 2 and the filter.
void launch_clear(const DeviceFrame& f, cudaStream_t stream);
void launch_sample_pattern(const DeviceFrame& f, int32_t* xy, cudaStream_t stream);
void launch_resolve(const DeviceFrame& f, int device, cudaStream_t stream);
void launch_filter(const DeviceFrame& f, cudaStream_t stream);

}  // namespace reyes::gpu::detail
