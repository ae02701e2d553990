// One entry point to render a frame on either backend (render, bench, verify and the tests
// all use it): it checks that the chosen backend honours every setting, refusing one it does
// not with a clear error (never ignoring it), and dispatches.
#pragma once

#include <stdexcept>
#include <string>

#include "reyes/frame/frame_output.h"
#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace reyes {

// A setting the chosen backend does not honour (a usage error: exit 64).
struct SettingRefused : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// The backend cannot run here: not built, or no usable device (exit 69).
struct BackendUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws SettingRefused naming the setting and what to do instead.
void check_settings(const RenderSettings& settings);
// The same for settings this scene cannot use (a frame with motion blur or depth of field has
// no nearest-neighbour fill, and its GPU megakernel is built for --gpu-min-blocks 1 only).
void check_settings(const Scene& scene, const RenderSettings& settings);

// Whether `backend` can render on this machine; the reason when not.
bool backend_available(Backend backend, std::string* reason, int gpu_device = 0);
bool gpu_backend_built();

// What `reyes bench` reports about the GPU (empty / 0 without one).
std::string gpu_device_name(int device = 0);
double gpu_copy_bandwidth_gbs(int device = 0);  // device-to-device, read + write, 1 GiB copies
bool gpu_verification_build();

// Checks the settings and the frame's resources (reyes/frame/resource_limits.h: estimated
// memory, sample count), then renders with settings.backend. Throws SettingRefused,
// BackendUnavailable, ResourceLimitExceeded (also from the split's work-item limit), or
// std::runtime_error from the backend.
FrameOutput render_frame(const Scene& scene, const RenderSettings& settings);

}  // namespace reyes
