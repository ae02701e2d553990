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

#include "render_option_table.h"
#include "reyes/backend/render.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/compare/frame_warnings.h"
#include "reyes/frame/device_fault.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/frame/resource_limits.h"
#include "reyes/io/dump.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {

void add_render_cli_options(CLI::App* app, RenderCliOptions& o) {
  for (const RenderOptionRow& row : render_option_rows())
    if (row.role != OptionRole::kBackend && row.role != OptionRole::kGpuSwitch)
      add_option_row(app, row, o);
}

void add_backend_option(CLI::App* app, RenderCliOptions& o, bool allow_both) {
  CLI::Option* opt = add_option_row(app, *find_render_option("backend"), o);
  if (allow_both)
    opt->check(CLI::IsMember({"cpu", "gpu", "both"}));
  else
    opt->check(CLI::IsMember({"cpu", "gpu"}))
        ->description("cpu (reference) or gpu (CUDA megakernel)");
}

void add_gpu_cli_options(CLI::App* app, RenderCliOptions& o, bool with_schedule) {
  for (const RenderOptionRow& row : render_option_rows())
    if (row.role == OptionRole::kGpuSwitch &&
        (with_schedule || std::string(row.key) != "gpu_schedule"))
      add_option_row(app, row, o);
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
  refuse_unread_options(o, backend);
  if (backend == Backend::kCpu) {
    s.precision = o.precision == "double" ? Precision::kDouble : Precision::kFloat;
    s.threads = o.threads;
    apply_limits(o, s);
    return s;
  }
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

}  // namespace reyes
