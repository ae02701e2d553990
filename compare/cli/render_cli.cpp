#include "render_cli.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <new>
#include <stdexcept>

#include "reyes/backend/render.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/compare/frame_warnings.h"
#include "reyes/frame/device_fault.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/frame/resource_limits.h"
#include "reyes/io/dump.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {

bool RenderCliOptions::any_gpu_option_given() const {
  for (const CLI::Option* opt : gpu_given)
    if (opt && opt->count() > 0) return true;
  return false;
}

bool RenderCliOptions::any_cpu_only_option_given() const {
  for (const CLI::Option* opt : cpu_given)
    if (opt && opt->count() > 0) return true;
  return false;
}

void add_render_cli_options(CLI::App* app, RenderCliOptions& o) {
  app->add_option("--resolution", o.resolution, "Image size WxH (overrides Format)");
  app->add_option("--spp", o.spp, "Samples per pixel (overrides PixelSamples)")
      ->check(CLI::Range(1, 1024));
  app->add_option("--shading-rate", o.shading_rate,
                  "Micropolygon area in pixels (overrides ShadingRate)")
      ->check(CLI::PositiveNumber);
  o.cpu_given.push_back(
      app->add_option("--threads", o.threads, "CPU worker threads (0 = all cores; CPU only)")
          ->check(CLI::NonNegativeNumber));
  o.cpu_given.push_back(app->add_option("--precision", o.precision,
                                        "Scalar type of the geometry pipeline (double: CPU only)")
                            ->check(CLI::IsMember({"float", "double"}))
                            ->capture_default_str());
  app->add_option("--raster", o.raster,
                  "bbox: precise bounding-box sampling; nearest: fast nearest-neighbour fill")
      ->check(CLI::IsMember({"bbox", "nearest"}))
      ->capture_default_str();
  app->add_option("--dicing", o.dicing,
                  "watertight: neighbouring grids agree on every shared edge, so no crack opens "
                  "between them (the default; Option \"dice\" \"watertight\" [1]); per-leaf: "
                  "each leaf diced at its own rate, fewer micropolygons, cracks possible")
      ->check(CLI::IsMember({"watertight", "per-leaf"}));
  app->add_option("--displacement", o.displacement,
                  "on: primitives with a Displacement shader are displaced in Dice (the "
                  "default); off: rendered as if they had none (no displacement, no "
                  "displacementbound), to see what displacement costs")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app->add_option("--sampler", o.sampler,
                  "How motion-blur times and lens positions are shared across pixels: coherent "
                  "(every pixel's sample s has the same ones: fastest, correlated error), random "
                  "(each sample its own: least structured error, most samples tested) or "
                  "repetitive (a --repeat-tile square of pixels repeats across the image)")
      ->check(CLI::IsMember({"coherent", "random", "repetitive"}))
      ->capture_default_str();
  app->add_option("--repeat-tile", o.repeat_tile,
                  "Tile size in pixels of the repetitive sampler (1 is coherent)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app->add_option("--seed", o.seed, "Seed of the sample-position hash")->capture_default_str();
  app->add_flag("--quiet,-q", o.quiet,
                "No progress or summary on stderr (warnings and errors are still printed)");
  app->add_flag("--strict", o.strict,
                "Treat every warning (skipped primitives and requests, unknown surfaces, geometry "
                "dropped while rendering) as an error: exit 65 with nothing written (for CI)");
  app->add_option("--max-memory", o.max_memory,
                  "Refuse a frame whose estimated host memory exceeds this (e.g. 8G, 512M; "
                  "default: the machine's available memory): exit 71 before anything is "
                  "allocated")
      ->check(CLI::Validator(
          [](std::string& s) -> std::string {
            uint64_t bytes = 0;
            if (!parse_byte_size(s, bytes) || bytes == 0)
              return "'" + s + "' is not a memory size (e.g. 8G, 512M, 1073741824)";
            return {};
          },
          "SIZE"));
  app->add_option("--max-work-items", o.max_work_items,
                  "Refuse a frame whose Bound/Split needs more work items (bound tests) than "
                  "this: exit 71 (default " +
                      std::to_string(kDefaultMaxWorkItems) + ")")
      ->check(CLI::PositiveNumber);
}

void add_backend_option(CLI::App* app, RenderCliOptions& o, bool allow_both) {
  if (allow_both)
    app->add_option("--backend", o.backend, "cpu (reference), gpu (CUDA megakernel) or both")
        ->check(CLI::IsMember({"cpu", "gpu", "both"}))
        ->capture_default_str();
  else
    app->add_option("--backend", o.backend, "cpu (reference) or gpu (CUDA megakernel)")
        ->check(CLI::IsMember({"cpu", "gpu"}))
        ->capture_default_str();
}

void add_gpu_cli_options(CLI::App* app, RenderCliOptions& o, bool with_schedule) {
  if (with_schedule)
    o.gpu_given.push_back(
        app->add_option("--gpu-schedule", o.gpu_schedule,
                        "GPU: megakernel (persistent, queues) or multipass (kernel per stage)")
            ->check(CLI::IsMember({"megakernel", "multipass"}))
            ->capture_default_str());
  o.gpu_given.push_back(app->add_option("--gpu-device", o.gpu_device, "GPU: CUDA device index")
                            ->check(CLI::NonNegativeNumber)
                            ->capture_default_str());
  o.gpu_given.push_back(
      app->add_option("--gpu-min-blocks", o.gpu_min_blocks,
                      "GPU: megakernel __launch_bounds__ min blocks per SM (1, 2 or 4: fewer "
                      "registers, more warps, spills)")
          ->check(CLI::IsMember({1, 2, 4}))
          ->capture_default_str());
  o.gpu_given.push_back(
      app->add_option("--gpu-sample-table", o.gpu_sample_table,
                      "GPU: on: the rasterizer reads sample positions from a table; off: "
                      "re-hash them (same positions)")
          ->check(CLI::IsMember({"on", "off"}))
          ->capture_default_str());
  o.gpu_given.push_back(
      app->add_option("--gpu-resolve", o.gpu_resolve,
                      "GPU colour pass: table (per sample, through a micropolygon-id table) or "
                      "raster (re-rasterize every micropolygon)")
          ->check(CLI::IsMember({"table", "raster"}))
          ->capture_default_str());
  o.gpu_given.push_back(
      app->add_option("--gpu-filter", o.gpu_filter,
                      "GPU pixel filter: tiled (shared-memory tiles) or direct (thread per pixel)")
          ->check(CLI::IsMember({"tiled", "direct"}))
          ->capture_default_str());
  o.gpu_given.push_back(
      app->add_option("--gpu-max-memory", o.gpu_max_memory,
                      "GPU: device memory the frame may hold (e.g. 4G; default: "
                      "what the device has); a sample buffer over it is sampled in bands, a "
                      "frame that still does not fit is refused, exit 71"));
  o.gpu_given.push_back(
      app->add_option("--gpu-band-rows", o.gpu_band_rows,
                      "GPU: sample the frame in bands of at most N rows (each band runs the "
                      "geometry again; same image); 0: bands only when the sample buffer does "
                      "not fit the device")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str());
  // A test hook, not a setting: hidden from --help, documented in docs/reliability.md.
  o.gpu_given.push_back(app->add_option("--gpu-inject-fault", o.gpu_inject_fault,
                                        "testing: trap (a kernel traps before the frame)")
                            ->check(CLI::IsMember({"trap"}))
                            ->group(""));
}

void apply_overrides(Scene& scene, const RenderCliOptions& o) {
  RenderOptions& opt = scene.options;
  if (!o.resolution.empty()) {
    int w = 0, h = 0;
    char x = 0;
    char extra = 0;
    if (std::sscanf(o.resolution.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 ||
        (x != 'x' && x != 'X') || w <= 0 || h <= 0 || w > 32768 || h > 32768)
      throw std::invalid_argument("--resolution: expected WxH with 1 <= W,H <= 32768, got '" +
                                  o.resolution + "'");
    opt.xres = w;
    opt.yres = h;
  }
  if (o.spp > 0) strata_for_spp(o.spp, opt.pixel_samples_x, opt.pixel_samples_y);
  if (o.shading_rate > 0) opt.shading_rate = o.shading_rate;
  if (!o.dicing.empty()) opt.crack_free_dicing = o.dicing == "watertight";
  opt.displacement = o.displacement != "off";
  update_camera(opt);
}

Scene load_scene(const std::string& path, const RenderCliOptions& o) {
  RibParseOptions po;
  po.warnings = &std::cerr;  // -q silences progress, never warnings
  Scene scene = parse_rib_file(path, po);
  apply_overrides(scene, o);
  return scene;
}

int report_error(const char* command, const std::exception& e) {
  if (const auto* rib = dynamic_cast<const RibError*>(&e)) {
    std::cerr << rib->what() << "\n";
    std::error_code ec;
    const bool missing = rib->line == 0 && !std::filesystem::is_regular_file(rib->file, ec);
    return missing ? kExitNoInput : kExitBadInput;
  }
  std::cerr << "reyes " << command << ": ";
  if (dynamic_cast<const std::bad_alloc*>(&e)) {
    std::cerr << "out of memory (lower --resolution or --spp, or raise --shading-rate)\n";
    return kExitOutOfMemory;
  }
  std::cerr << e.what() << "\n";
  if (dynamic_cast<const DeviceFault*>(&e)) {
    std::cerr << "reyes " << command << ": the frame was lost on the GPU; nothing was written\n";
    return kExitInternal;
  }
  if (dynamic_cast<const ResourceLimitExceeded*>(&e)) return kExitOutOfMemory;
  if (dynamic_cast<const BackendUnavailable*>(&e)) return kExitUnavailable;
  if (dynamic_cast<const std::invalid_argument*>(&e)) return kExitUsage;  // SettingRefused too
  return kExitInternal;
}

int load_scene_or_report(const std::string& path, const RenderCliOptions& o, const char* command,
                         Scene& scene) {
  try {
    scene = load_scene(path, o);
  } catch (const std::exception& e) {
    return report_error(command, e);
  }
  return check_strict(o, command, scene);
}

int check_strict(const RenderCliOptions& o, const char* command, const Scene& scene) {
  if (!o.strict || scene.warnings.empty()) return kExitOk;
  std::cerr << "reyes " << command << ": --strict: " << scene.warnings.size() << " warning(s) in "
            << scene.source_path << " (" << warning_counts_text(scene.warning_counts)
            << "); fix the scene or drop --strict\n";
  return kExitBadInput;
}

int read_dump_or_report(const std::string& dir, const char* command, StageData& data) {
  try {
    data = read_dump(dir);
    return kExitOk;
  } catch (const std::exception& e) {
    std::cerr << "reyes " << command << ": " << e.what() << "\n";
    std::error_code ec;
    return std::filesystem::is_directory(dir, ec) ? kExitBadInput : kExitNoInput;
  }
}

namespace {

void apply_limits(const RenderCliOptions& o, RenderSettings& s) {
  if (!o.max_memory.empty() && !parse_byte_size(o.max_memory, s.max_memory_bytes))
    throw std::invalid_argument("--max-memory: '" + o.max_memory + "' is not a memory size");
  s.max_work_items = o.max_work_items;
}

}  // namespace

std::vector<Backend> backends_of(const std::string& name) {
  if (name == "both") return {Backend::kCpu, Backend::kGpu};
  return {name == "gpu" ? Backend::kGpu : Backend::kCpu};
}

RenderSettings render_settings_for(const RenderCliOptions& o, Backend backend) {
  RenderSettings s;
  s.backend = backend;
  s.rasterizer = o.raster == "nearest" ? Rasterizer::kNearest : Rasterizer::kBoundingBox;
  s.seed = o.seed;
  s.time_lens = o.sampler == "coherent"     ? TimeLensStrategy::kCoherent
                : o.sampler == "repetitive" ? TimeLensStrategy::kRepetitive
                                            : TimeLensStrategy::kRandom;
  s.repeat_tile = o.repeat_tile;
  if (backend == Backend::kCpu) {
    if (o.any_gpu_option_given() && o.backend == "cpu")
      throw SettingRefused("the --gpu-* options do not apply to --backend cpu");
    s.precision = o.precision == "double" ? Precision::kDouble : Precision::kFloat;
    s.threads = o.threads;
    apply_limits(o, s);
    return s;
  }
  if (o.precision != "float")
    throw SettingRefused(
        "--precision double: the GPU backend renders in float only; use --backend cpu for the "
        "double-precision reference");
  if (o.backend == "gpu" && o.any_cpu_only_option_given() && o.threads != 0)
    throw SettingRefused("--threads does not apply to --backend gpu (CPU worker threads)");
  GpuSettings& g = s.gpu;
  g.schedule = o.gpu_schedule == "multipass" ? GpuSchedule::kMultipass : GpuSchedule::kMegakernel;
  g.device = o.gpu_device;
  g.megakernel_min_blocks = o.gpu_min_blocks;
  g.sample_table = o.gpu_sample_table != "off";
  g.resolve = o.gpu_resolve == "raster" ? GpuResolve::kRaster : GpuResolve::kTable;
  g.filter = o.gpu_filter == "direct" ? GpuFilter::kDirect : GpuFilter::kTiled;
  if (!o.gpu_max_memory.empty() &&
      (!parse_byte_size(o.gpu_max_memory, g.max_device_memory) || g.max_device_memory == 0))
    throw std::invalid_argument("--gpu-max-memory: '" + o.gpu_max_memory +
                                "' is not a memory size");
  g.band_rows = o.gpu_band_rows;
  g.inject_trap = o.gpu_inject_fault == "trap";
  apply_limits(o, s);
  return s;
}

void attach_progress(RenderSettings& settings, bool quiet) {
  if (quiet) return;
  using Clock = std::chrono::steady_clock;
  struct State {
    Clock::time_point frame_start = Clock::now(), stage_start, last_line;
    std::string stage;
    bool terminal = ::isatty(STDERR_FILENO) == 1;
  };
  auto state = std::make_shared<State>();
  settings.progress = [state](const char* stage, double fraction) {
    State& st = *state;
    const Clock::time_point now = Clock::now();
    if (st.stage != stage) {
      st.stage = stage;
      st.stage_start = now;
      st.last_line = Clock::time_point();
    }
    const double in_stage = std::chrono::duration<double>(now - st.stage_start).count();
    const double total = std::chrono::duration<double>(now - st.frame_start).count();
    const bool done = fraction >= 1.0;
    if (!st.terminal && !done && fraction > 0 && now - st.last_line < std::chrono::seconds(1))
      return;  // plain lines in logs: the start, the end, and one a second in between
    st.last_line = now;
    char left[48] = "";
    if (!done && fraction > 0.01 && in_stage > 0.5)
      std::snprintf(left, sizeof left, ", ~%.1f s left", in_stage * (1 - fraction) / fraction);
    std::fprintf(stderr, "%s[reyes %7.2fs] %-12s %3d%%  %.1f s%s%s", st.terminal ? "\r" : "", total,
                 stage, int(fraction * 100), in_stage, left, st.terminal ? "\033[K" : "\n");
    if (st.terminal && done) std::fputc('\n', stderr);
    std::fflush(stderr);
  };
}

std::string settings_summary(const Scene& scene, const RenderSettings& s) {
  return "spp=" + std::to_string(scene.options.pixel_samples_x * scene.options.pixel_samples_y) +
         " shading_rate=" + std::to_string(scene.options.shading_rate) +
         " raster=" + rasterizer_name(s.rasterizer) + " sampler=" + time_lens_name(s.time_lens) +
         (s.time_lens == TimeLensStrategy::kRepetitive ? ":" + std::to_string(s.repeat_tile)
                                                       : std::string()) +
         " seed=" + std::to_string(s.seed);
}

}  // namespace reyes
