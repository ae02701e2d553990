// Options shared by the commands that render (render, verify, bench): scene overrides, render
// settings, the backend and the GPU's switches, with one parser and one meaning everywhere;
// and the mapping of errors to the exit-code table (reyes/compare/exit_codes.h).
#pragma once

#include <cstdint>
#include <exception>
#include <set>
#include <string>
#include <vector>

#include "reyes/compare/pixel_samples.h"  // strata_for_spp, for --spp
#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace reyes {

// The fields of the render options; render_option_table.cpp defines each one (flag, help,
// reach, how it is printed), the field's initializer is its default.
struct RenderCliOptions {
  std::string resolution;  // "WxH"; empty: the scene's Format
  int spp = 0;             // 0: the scene's PixelSamples
  float shading_rate = 0;  // 0: the scene's ShadingRate
  int threads = 0;
  std::string precision = "float";
  std::string raster = "bbox";
  std::string dicing;               // "watertight" | "per-leaf"; empty: the scene's Option "dice"
  std::string displacement = "on";  // "on" | "off": the scene's Displacement shaders or none
  std::string sampler = "random";
  int repeat_tile = 4;
  uint32_t seed = 0;
  std::string backend = "cpu";
  bool quiet = false;           // no progress or summary; warnings and errors are still printed
  bool strict = false;          // any warning (scene or render) is an error: exit 65
  std::string max_memory;       // "8G"; empty: the machine's available memory
  uint64_t max_work_items = 0;  // 0: kDefaultMaxWorkItems
  // GPU switches (RenderSettings::gpu).
  std::string gpu_schedule = "megakernel";
  int gpu_device = 0;
  int gpu_min_blocks = 1;
  std::string gpu_sample_table = "on";
  std::string gpu_resolve = "table";
  std::string gpu_filter = "tiled";
  std::string gpu_max_memory;    // "4G"; empty: what the device has
  int gpu_band_rows = 0;         // 0: bands only when the sample buffer does not fit
  std::string gpu_inject_fault;  // testing: "trap"
  // The keys (render_option_table.h) of the options the command line gave: one given to a
  // command whose backend does not read it is refused.
  std::set<std::string> given;
};

// Adds the scene overrides and render settings to `app`.
void add_render_cli_options(CLI::App* app, RenderCliOptions& o);
// Adds --backend (cpu|gpu, or cpu|gpu|both with `allow_both`).
void add_backend_option(CLI::App* app, RenderCliOptions& o, bool allow_both);
// Adds the GPU switches; --gpu-schedule too unless the command has its own.
void add_gpu_cli_options(CLI::App* app, RenderCliOptions& o, bool with_schedule);

// Parses the scene (RibError on bad input) and applies the overrides.
Scene load_scene(const std::string& path, const RenderCliOptions& o);
void apply_overrides(Scene& scene, const RenderCliOptions& o);
// load_scene for a subcommand: prints the error (RIB errors as file:line:column, others
// prefixed "reyes COMMAND:") and returns its exit code, or kExitOk with the scene loaded.
int load_scene_or_report(const std::string& path, const RenderCliOptions& o, const char* command,
                         Scene& scene);

// The settings for a render on `backend` (cpu or gpu): the options that apply to it. Throws
// SettingRefused when an option given on the command line does not apply to that backend.
RenderSettings render_settings_for(const RenderCliOptions& o, Backend backend);
// The backends named by --backend ("both": cpu, then gpu).
std::vector<Backend> backends_of(const std::string& name);

// Picks strata for N samples per pixel: the most square factorisation.
void strata_for_spp(int spp, int& strata_x, int& strata_y);

// Shows progress on stderr (nothing when quiet): on a terminal one line per stage that moves
// in place (percent, time in the stage, time left); otherwise plain lines, at most one a
// second per stage.
void attach_progress(RenderSettings& settings, bool quiet);

// With --strict, a scene with warnings (or a frame with render warnings, `frame_warnings` > 0)
// is refused: prints why and returns kExitBadInput; else kExitOk.
int check_strict(const RenderCliOptions& o, const char* command, const Scene& scene);

// Prints "reyes COMMAND: what" (a RIB error as it is) and returns the exit code for an error
// that happened while reading input or rendering: 64 refused setting or bad value, 65 invalid
// input, 66 missing input, 69 backend unavailable, 71 out of memory, 70 anything else.
int report_error(const char* command, const std::exception& e);

// Reads a dump directory; on failure prints why and returns 66 (missing) or 65 (invalid).
struct StageData;
int read_dump_or_report(const std::string& dir, const char* command, StageData& data);

}  // namespace reyes
