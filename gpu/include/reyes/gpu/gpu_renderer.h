// The CUDA renderer's public interface. No CUDA types appear here, so host code built by the
// ordinary C++ compiler (and OpenEXR/Imath users) can include it.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "reyes/frame/frame_output.h"
#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace reyes::gpu {

enum class Schedule {
  kMegakernel,  // one persistent kernel, procedures feeding each other through queues
  kMultipass,   // baseline: one launch per split level, then dice/shade, then sample
};

struct GpuSettings {
  Schedule schedule = Schedule::kMegakernel;
  int device = 0;
  // Testing: start every queue and pool at this many items (0: the remembered capacities).
  // Small values force the overflow path (rerun with doubled capacities).
  uint32_t initial_capacity = 0;
};

struct GpuFrameTimings {
  double frame_ms = 0;                     // patches in to resolved image, upload excluded
  std::map<std::string, double> stage_ms;  // per kernel / phase, CUDA events
  // Per-procedure counters and queue high-water marks (e.g. "split.popped",
  // "queue.dice.high_water", "attempts"): what `reyes bench` reports.
  std::map<std::string, uint64_t> counters;
};

// False (with the reason) when no CUDA device can be used.
bool device_available(std::string* reason);
std::string device_name();

// Device-to-device copy bandwidth (bytes read + written per second, GB/s) measured with a
// cudaMemcpy of `bytes`: the bandwidth floor's denominator in `reyes bench`.
double measure_device_bandwidth_gbs(size_t bytes = size_t(1) << 30, int repeats = 10);

// True when built with REYES_VERIFICATION_BUILD (strict IEEE on the device too).
bool verification_build();

// Renders one frame; the FrameOutput matches the reference's (image, stats, stage data).
FrameOutput render_gpu(const Scene& scene, const RenderSettings& settings,
                       const GpuSettings& gpu_settings, GpuFrameTimings* timings = nullptr);

}  // namespace reyes::gpu
