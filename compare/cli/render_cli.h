// Options shared by the commands that render (render, verify, bench): scene overrides,
// render settings and the backend, with one parser and one meaning everywhere.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "reyes/cpu/cpu_renderer.h"
#include "reyes/scene/scene.h"

namespace CLI {
class App;
}

namespace reyes {

struct RenderCliOptions {
  std::string resolution;  // "WxH"; empty: the scene's Format
  int spp = 0;             // 0: the scene's PixelSamples
  float shading_rate = 0;  // 0: the scene's ShadingRate
  int threads = 0;
  std::string precision = "float";
  std::string raster = "bbox";
  std::string sampler = "random";
  uint32_t seed = 0;
  std::string backend = "cpu";
  std::string gpu_schedule = "megakernel";
  bool quiet = false;
};

// Adds the options to `app`. `with_backend` adds --backend and --gpu-schedule too.
void add_render_cli_options(CLI::App* app, RenderCliOptions& o, bool with_backend);

// Parses the scene (RibError on bad input) and applies the overrides.
Scene load_scene(const std::string& path, const RenderCliOptions& o);
void apply_overrides(Scene& scene, const RenderCliOptions& o);
// load_scene for a subcommand: prints the error (RIB errors as file:line:column, others
// prefixed "reyes COMMAND:") and returns false instead of throwing.
bool load_scene_or_report(const std::string& path, const RenderCliOptions& o, const char* command,
                          Scene& scene);
RenderSettings render_settings_from(const RenderCliOptions& o);

// Picks strata for N samples per pixel: the most square factorisation.
void strata_for_spp(int spp, int& strata_x, int& strata_y);

// What a GPU frame reports beyond FrameOutput (CUDA-event times, per-procedure counters and
// queue high-water marks), for --stats.
struct GpuRunReport {
  std::string device;
  double frame_ms = 0;
  std::map<std::string, double> stage_ms;
  std::map<std::string, uint64_t> counters;
};

// Renders with o.backend ("cpu" or "gpu"); throws std::runtime_error with a clear message when
// the GPU backend is not built or no device is present. `gpu_report` is filled for the GPU.
FrameOutput render_with_backend(const Scene& scene, const RenderSettings& settings,
                                const RenderCliOptions& o, GpuRunReport* gpu_report = nullptr);

// Writes "stage ... 42%" progress lines to stderr (nothing when quiet).
void attach_progress(RenderSettings& settings, bool quiet);

}  // namespace reyes
