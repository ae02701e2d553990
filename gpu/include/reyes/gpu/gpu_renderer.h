// The CUDA renderer's public interface. No CUDA types appear here, so host code built by the
// ordinary C++ compiler (and OpenEXR/Imath users) can include it. Its switches are
// RenderSettings::gpu (reyes/frame/render_settings.h).
#pragma once

#include <cstddef>
#include <string>

#include "reyes/frame/frame_output.h"
#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace reyes::gpu {

// False (with the reason) when CUDA device `device` cannot run this build's kernels.
bool device_available(std::string* reason, int device = 0);
std::string device_name(int device = 0);

// Device-to-device copy bandwidth (bytes read + written per second, GB/s) measured with a
// cudaMemcpy of `bytes`: the bandwidth floor's denominator in `reyes bench`.
double measure_device_bandwidth_gbs(size_t bytes = size_t(1) << 30, int repeats = 10,
                                    int device = 0);

// True when built with REYES_VERIFICATION_BUILD (strict IEEE on the device too).
bool verification_build();

// Renders one frame with settings.gpu; the FrameOutput matches the CPU reference's (image,
// stats, stage data). stats.frame_ms is the CUDA-event frame time, stats.counters the
// per-procedure counters and queue high-water marks. Throws std::runtime_error on CUDA errors.
// The caller refuses settings the GPU does not honour (double precision, CPU threads): see
// reyes/backend/render.h.
FrameOutput render_gpu(const Scene& scene, const RenderSettings& settings);

}  // namespace reyes::gpu
