// The CUDA renderer's public interface. No CUDA types appear here, so host code built by the
// ordinary C++ compiler (and OpenEXR/Imath users) can include it.
#pragma once

#include <map>
#include <string>

#include "reyes/pipeline/reference_renderer.h"

namespace reyes::gpu {

enum class Schedule {
  kMegakernel,  // one persistent kernel, procedures feeding each other through queues
  kMultipass,   // baseline: one launch per split level, then dice/shade, then sample
};

struct GpuSettings {
  Schedule schedule = Schedule::kMegakernel;
  int device = 0;
};

struct GpuFrameTimings {
  double frame_ms = 0;                    // patches in to resolved image, upload excluded
  std::map<std::string, double> stage_ms;  // per kernel / phase, CUDA events
};

// False (with the reason) when no CUDA device can be used.
bool device_available(std::string* reason);
std::string device_name();

// Renders one frame; the FrameOutput matches the reference's (image, stats, stage data).
FrameOutput render_gpu(const Scene& scene, const RenderSettings& settings,
                       const GpuSettings& gpu_settings, GpuFrameTimings* timings = nullptr);

}  // namespace reyes::gpu
