#include "reyes/backend/render.h"

#include "reyes/cpu/cpu_renderer.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/frame/resource_limits.h"
#ifdef REYES_HAVE_GPU
#include "reyes/gpu/gpu_renderer.h"
#endif

namespace reyes {

void check_settings(const RenderSettings& s) {
  if (s.backend == Backend::kGpu) {
    if (s.precision != Precision::kFloat)
      throw SettingRefused(
          "--precision double: the GPU backend renders in float only; use --backend cpu for "
          "the double-precision reference");
    if (s.threads != 0)
      throw SettingRefused(
          "--threads: CPU worker threads do not apply to the GPU backend; drop --threads or "
          "use --backend cpu");
    const GpuSettings& g = s.gpu;
    if (g.megakernel_min_blocks != 1 && g.megakernel_min_blocks != 2 &&
        g.megakernel_min_blocks != 4)
      throw SettingRefused("--gpu-min-blocks: " + std::to_string(g.megakernel_min_blocks) +
                           " is not one of the compiled variants 1, 2, 4");
    if (g.megakernel_min_blocks != 1 && g.schedule != GpuSchedule::kMegakernel)
      throw SettingRefused("--gpu-min-blocks applies to the megakernel schedule only");
    return;
  }
  if (s.gpu != GpuSettings{})
    throw SettingRefused("GPU settings (" + gpu_settings_text(s.gpu) +
                         ") do not apply to the CPU backend; drop them or use --backend gpu");
}

void check_settings(const Scene& scene, const RenderSettings& s) {
  check_settings(s);
  try {
    check_frame_settings(scene, s);
  } catch (const std::invalid_argument& e) {
    throw SettingRefused(e.what());
  }
  if (s.backend == Backend::kGpu && s.gpu.megakernel_min_blocks != 1 &&
      frame_motion(scene).sampled_3d())
    throw SettingRefused("--gpu-min-blocks " + std::to_string(s.gpu.megakernel_min_blocks) +
                         ": the megakernel for motion blur and depth of field is built with min "
                         "blocks 1 only; leave --gpu-min-blocks at 1 for this scene");
}

bool gpu_backend_built() {
#ifdef REYES_HAVE_GPU
  return true;
#else
  return false;
#endif
}

bool backend_available(Backend backend, std::string* reason, int gpu_device) {
  if (backend == Backend::kCpu) return true;
#ifdef REYES_HAVE_GPU
  return gpu::device_available(reason, gpu_device);
#else
  (void)gpu_device;
  if (reason)
    *reason = "this build has no GPU backend (configure with nvcc available, REYES_ENABLE_CUDA=ON)";
  return false;
#endif
}

std::string gpu_device_name(int device) {
#ifdef REYES_HAVE_GPU
  return gpu::device_name(device);
#else
  (void)device;
  return "none (no GPU backend in this build)";
#endif
}

double gpu_copy_bandwidth_gbs(int device) {
#ifdef REYES_HAVE_GPU
  return gpu::measure_device_bandwidth_gbs(size_t(1) << 30, 10, device);
#else
  (void)device;
  return 0;
#endif
}

bool gpu_verification_build() {
#ifdef REYES_HAVE_GPU
  return gpu::verification_build();
#else
  return false;
#endif
}

FrameOutput render_frame(const Scene& scene, const RenderSettings& settings) {
  check_settings(scene, settings);
  check_frame_resources(scene, settings);
  if (settings.backend == Backend::kCpu) return render_cpu(scene, settings);
  std::string reason;
  if (!backend_available(Backend::kGpu, &reason, settings.gpu.device))
    throw BackendUnavailable("--backend gpu: " + reason);
#ifdef REYES_HAVE_GPU
  return gpu::render_gpu(scene, settings);
#else
  throw BackendUnavailable("--backend gpu: " + reason);
#endif
}

}  // namespace reyes
