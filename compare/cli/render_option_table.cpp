// The render option table. To add an option: add its field to RenderCliOptions
// (render_cli.h), one row to kRows below, and read the field where it takes effect
// (apply_overrides for a scene override, render_settings_for for a setting). The command
// line, --help, the refusals, the sweep's plan and cache key, the reproduce and job commands,
// the reference tag and the EXR settings line pick it up; render_option_table_test walks
// every row.
#include "render_option_table.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "reyes/backend/render.h"
#include "reyes/compare/slurm.h"  // shell_quote
#include "reyes/frame/resource_limits.h"

namespace reyes {

namespace {

std::string number_text(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// Reference-tag parts.
std::string tag_as_is(const std::string& v) {
  return v;
}
std::string tag_spp(const std::string& v) {
  return "spp" + v;
}
std::string tag_shading_rate(const std::string& v) {
  char b[32];
  std::snprintf(b, sizeof b, "sr%g", std::stod(v));
  return b;
}
std::string tag_repeat_tile(const std::string& v) {
  return "tile" + v;
}
std::string tag_seed(const std::string& v) {
  return "seed" + v;
}
std::string tag_dicing(const std::string& v) {
  return v == "per-leaf" ? "perleaf" : "";
}
std::string tag_displacement(const std::string& v) {
  return v == "off" ? "nodisp" : "";
}

void check_memory_size(CLI::Option* opt) {
  opt->check(CLI::Validator(
      [](std::string& s) -> std::string {
        uint64_t bytes = 0;
        if (!parse_byte_size(s, bytes) || bytes == 0)
          return "'" + s + "' is not a memory size (e.g. 8G, 512M, 1073741824)";
        return {};
      },
      "SIZE"));
}

template <int kLo, int kHi>
void check_range(CLI::Option* opt) {
  opt->check(CLI::Range(kLo, kHi));
}

template <int kLo, int kHi>
void check_range_show_default(CLI::Option* opt) {
  opt->check(CLI::Range(kLo, kHi))->capture_default_str();
}

void check_positive(CLI::Option* opt) {
  opt->check(CLI::PositiveNumber);
}

void check_non_negative(CLI::Option* opt) {
  opt->check(CLI::NonNegativeNumber)->capture_default_str();
}

void show_default(CLI::Option* opt) {
  opt->capture_default_str();
}

// CLI11's IsMember needs its list at the call; one function per list keeps the rows plain.
#define REYES_CHOICE(name, ...)                                                              \
  void name(CLI::Option* opt) {                                                              \
    opt->check(CLI::IsMember(std::vector<std::string>{__VA_ARGS__}))->capture_default_str(); \
  }
REYES_CHOICE(choose_precision, "float", "double")
REYES_CHOICE(choose_raster, "bbox", "nearest")
REYES_CHOICE(choose_dicing, "watertight", "per-leaf")
REYES_CHOICE(choose_on_off, "on", "off")
REYES_CHOICE(choose_sampler, "coherent", "random", "repetitive")
REYES_CHOICE(choose_schedule, "megakernel", "multipass")
REYES_CHOICE(choose_resolve, "table", "raster")
REYES_CHOICE(choose_filter, "tiled", "direct")
REYES_CHOICE(choose_fault, "trap")
#undef REYES_CHOICE

void choose_min_blocks(CLI::Option* opt) {
  opt->check(CLI::IsMember({1, 2, 4}))->capture_default_str();
}

using O = RenderCliOptions;
using R = OptionRole;
using Reach = OptionReach;

// The image-changing rows come first, in the order their reference-tag parts are joined.
const std::vector<RenderOptionRow> kRows = {
    {"--resolution", "resolution", R::kSceneOverride, Reach::kAll, true, &O::resolution,
     "Image size WxH (overrides Format)", nullptr, tag_as_is,
     [](const Scene& sc, const RenderSettings&) {
       return std::to_string(sc.options.xres) + "x" + std::to_string(sc.options.yres);
     },
     false},
    {"--spp", "spp", R::kSceneOverride, Reach::kAll, true, &O::spp,
     "Samples per pixel (overrides PixelSamples)", check_range<1, 1024>, tag_spp,
     [](const Scene& sc, const RenderSettings&) {
       return std::to_string(sc.options.pixel_samples_x * sc.options.pixel_samples_y);
     }},
    {"--shading-rate", "shading_rate", R::kSceneOverride, Reach::kAll, true, &O::shading_rate,
     "Micropolygon area in pixels (overrides ShadingRate)", check_positive, tag_shading_rate,
     [](const Scene& sc, const RenderSettings&) { return number_text(sc.options.shading_rate); },
     false},
    {"--precision", "precision", R::kRenderSetting, Reach::kCpuBeyondDefault, true, &O::precision,
     "Scalar type of the geometry pipeline (double: CPU only)", choose_precision, tag_as_is,
     [](const Scene&, const RenderSettings& s) { return std::string(precision_name(s.precision)); },
     false},
    {"--raster", "raster", R::kRenderSetting, Reach::kAll, true, &O::raster,
     "bbox: precise bounding-box sampling; nearest: fast nearest-neighbour fill", choose_raster,
     tag_as_is,
     [](const Scene&, const RenderSettings& s) {
       return std::string(rasterizer_name(s.rasterizer));
     },
     false},
    {"--sampler", "sampler", R::kRenderSetting, Reach::kAll, true, &O::sampler,
     "How motion-blur times and lens positions are shared across pixels: coherent (every "
     "pixel's sample s has the same ones: fastest, correlated error), random (each sample its "
     "own: least structured error, most samples tested) or repetitive (a --repeat-tile square "
     "of pixels repeats across the image)",
     choose_sampler, tag_as_is,
     [](const Scene&, const RenderSettings& s) { return std::string(time_lens_name(s.time_lens)); },
     false},
    {"--repeat-tile", "repeat_tile", R::kRenderSetting, Reach::kAll, true, &O::repeat_tile,
     "Tile size in pixels of the repetitive sampler (1 is coherent)",
     check_range_show_default<1, 64>, tag_repeat_tile,
     [](const Scene&, const RenderSettings& s) { return std::to_string(s.repeat_tile); }},
    {"--seed", "seed", R::kRenderSetting, Reach::kAll, true, &O::seed,
     "Seed of the sample-position hash", show_default, tag_seed,
     [](const Scene&, const RenderSettings& s) { return std::to_string(s.seed); }, false},
    {"--dicing", "dicing", R::kSceneOverride, Reach::kAll, true, &O::dicing,
     "watertight: neighbouring grids agree on every shared edge, so no crack opens between "
     "them (the default; Option \"dice\" \"watertight\" [1]); per-leaf: each leaf diced at "
     "its own rate, fewer micropolygons, cracks possible",
     choose_dicing, tag_dicing,
     [](const Scene& sc, const RenderSettings&) {
       return std::string(sc.options.crack_free_dicing ? "watertight" : "per-leaf");
     },
     false},
    {"--displacement", "displacement", R::kSceneOverride, Reach::kAll, true, &O::displacement,
     "on: primitives with a Displacement shader are displaced in Dice (the default); off: "
     "rendered as if they had none (no displacement, no displacementbound), to see what "
     "displacement costs",
     choose_on_off, tag_displacement,
     [](const Scene& sc, const RenderSettings&) {
       return std::string(sc.options.displacement ? "on" : "off");
     },
     false},
    {"--threads", "threads", R::kRenderSetting, Reach::kCpu, false, &O::threads,
     "CPU worker threads (0 = all cores; CPU only)", check_non_negative, nullptr, nullptr, false},
    {"--max-memory", "max_memory", R::kLimit, Reach::kAll, false, &O::max_memory,
     "Refuse a frame whose estimated host memory exceeds this (e.g. 8G, 512M; default: the "
     "machine's available memory): exit 71 before anything is allocated",
     check_memory_size, nullptr, nullptr, false},
    {"--max-work-items", "max_work_items", R::kLimit, Reach::kAll, false, &O::max_work_items,
     "Refuse a frame whose Bound/Split needs more work items (bound tests) than this: exit 71 "
     "(default " +
         std::to_string(kDefaultMaxWorkItems) + ")",
     check_positive, nullptr, nullptr, false},
    {"--quiet,-q", "quiet", R::kConsole, Reach::kAll, false, &O::quiet,
     "No progress or summary on stderr (warnings and errors are still printed)", nullptr, nullptr,
     nullptr, false},
    {"--strict", "strict", R::kConsole, Reach::kAll, false, &O::strict,
     "Treat every warning (skipped primitives and requests, unknown surfaces, geometry dropped "
     "while rendering) as an error: exit 65 with nothing written (for CI)",
     nullptr, nullptr, nullptr, false},
    {"--backend", "backend", R::kBackend, Reach::kAll, false, &O::backend,
     // add_backend_option checks it: the commands that compare the backends take both.
     "cpu (reference), gpu (CUDA megakernel) or both", show_default, nullptr, nullptr, false},
    {"--gpu-schedule", "gpu_schedule", R::kGpuSwitch, Reach::kGpu, false, &O::gpu_schedule,
     "GPU: megakernel (persistent, queues) or multipass (kernel per stage)", choose_schedule,
     nullptr, nullptr, false},
    {"--gpu-device", "gpu_device", R::kGpuSwitch, Reach::kGpu, false, &O::gpu_device,
     "GPU: CUDA device index", check_non_negative, nullptr, nullptr, false},
    {"--gpu-min-blocks", "gpu_min_blocks", R::kGpuSwitch, Reach::kGpu, false, &O::gpu_min_blocks,
     "GPU: megakernel __launch_bounds__ min blocks per SM (1, 2 or 4: fewer registers, more "
     "warps, spills)",
     choose_min_blocks, nullptr, nullptr, false},
    {"--gpu-sample-table", "gpu_sample_table", R::kGpuSwitch, Reach::kGpu, false,
     &O::gpu_sample_table,
     "GPU: on: the rasterizer reads sample positions from a table; off: re-hash them (same "
     "positions)",
     choose_on_off, nullptr, nullptr, false},
    {"--gpu-resolve", "gpu_resolve", R::kGpuSwitch, Reach::kGpu, false, &O::gpu_resolve,
     "GPU colour pass: table (per sample, through a micropolygon-id table) or raster "
     "(re-rasterize every micropolygon)",
     choose_resolve, nullptr, nullptr, false},
    {"--gpu-filter", "gpu_filter", R::kGpuSwitch, Reach::kGpu, false, &O::gpu_filter,
     "GPU pixel filter: tiled (shared-memory tiles) or direct (thread per pixel)", choose_filter,
     nullptr, nullptr, false},
    {"--gpu-max-memory", "gpu_max_memory", R::kGpuSwitch, Reach::kGpu, false, &O::gpu_max_memory,
     "GPU: device memory the frame may hold (e.g. 4G; default: what the device has); a sample "
     "buffer over it is sampled in bands, a frame that still does not fit is refused, exit 71",
     nullptr, nullptr, nullptr, false},
    {"--gpu-band-rows", "gpu_band_rows", R::kGpuSwitch, Reach::kGpu, false, &O::gpu_band_rows,
     "GPU: sample the frame in bands of at most N rows (each band runs the geometry again; "
     "same image); 0: bands only when the sample buffer does not fit the device",
     check_non_negative, nullptr, nullptr, false},
    // A test hook, not a setting: hidden from --help, documented in docs/reliability.md.
    {"--gpu-inject-fault", "gpu_inject_fault", R::kGpuSwitch, Reach::kGpu, false,
     &O::gpu_inject_fault, "testing: trap (a kernel traps before the frame)", choose_fault, nullptr,
     nullptr, true},
};

std::string first_name(const char* flag) {
  const std::string f = flag;
  return f.substr(0, f.find(','));
}

}  // namespace

const std::vector<RenderOptionRow>& render_option_rows() {
  return kRows;
}

const RenderOptionRow* find_render_option(const std::string& key) {
  for (const RenderOptionRow& r : kRows)
    if (key == r.key) return &r;
  return nullptr;
}

std::string option_text(const RenderOptionRow& row, const RenderCliOptions& o) {
  return std::visit(
      [&o](auto member) -> std::string {
        const auto& v = o.*member;
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::string>)
          return v;
        else if constexpr (std::is_same_v<T, bool>)
          return v ? "true" : "false";
        else if constexpr (std::is_same_v<T, float>)
          return number_text(v);
        else
          return std::to_string(v);
      },
      row.field);
}

bool option_is_default(const RenderOptionRow& row, const RenderCliOptions& o) {
  static const RenderCliOptions defaults;
  return option_text(row, o) == option_text(row, defaults);
}

CLI::Option* add_option_row(CLI::App* app, const RenderOptionRow& row, RenderCliOptions& o) {
  CLI::Option* opt = std::visit(
      [&](auto member) -> CLI::Option* {
        auto& v = o.*member;
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, bool>)
          return app->add_flag(row.flag, v, row.help);
        else
          return app->add_option(row.flag, v, row.help);
      },
      row.field);
  if (row.check) row.check(opt);
  if (row.hidden) opt->group("");
  const std::string key = row.key;
  if (!std::holds_alternative<bool RenderCliOptions::*>(row.field))
    opt->each([&o, key](const std::string&) { o.given.insert(key); });
  return opt;
}

bool in_option_set(const RenderOptionRow& row, OptionSet set) {
  switch (set) {
    case OptionSet::kChangesImage:
      return row.changes_image;
    case OptionSet::kReachesRenderer:
      return row.role != OptionRole::kConsole;
    default:
      return true;
  }
}

std::string option_command_text(const RenderCliOptions& o, OptionSet set) {
  std::string s;
  for (const RenderOptionRow& row : kRows) {
    if (!in_option_set(row, set) || option_is_default(row, o)) continue;
    s += (s.empty() ? "" : " ") + first_name(row.flag);
    if (!std::holds_alternative<bool RenderCliOptions::*>(row.field))
      s += " " + shell_quote(option_text(row, o));
  }
  return s;
}

nlohmann::json options_to_json(const RenderCliOptions& o, OptionSet set) {
  nlohmann::json j = nlohmann::json::object();
  for (const RenderOptionRow& row : kRows)
    if (in_option_set(row, set)) j[row.key] = option_text(row, o);
  return j;
}

RenderCliOptions options_from_json(const nlohmann::json& j) {
  RenderCliOptions o;
  std::vector<std::string> words;
  for (const auto& [key, value] : j.items()) {
    const RenderOptionRow* row = find_render_option(key);
    if (!row) throw std::invalid_argument("unknown render option '" + key + "'");
    // Plans written before the values were text hold JSON numbers.
    const std::string text = value.is_string()    ? value.get<std::string>()
                             : value.is_boolean() ? (value.get<bool>() ? "true" : "false")
                                                  : value.dump();
    const bool flag = std::holds_alternative<bool RenderCliOptions::*>(row->field);
    if (text == option_text(*row, o) || (flag && text != "true")) continue;
    words.push_back(first_name(row->flag));
    if (!flag) words.push_back(text);
  }
  CLI::App app;
  add_render_cli_options(&app, o);
  add_backend_option(&app, o, true);
  add_gpu_cli_options(&app, o, true);
  std::reverse(words.begin(), words.end());  // CLI11 takes a vector last word first
  try {
    app.parse(words);
  } catch (const CLI::ParseError& e) {
    throw std::invalid_argument(std::string("render options: ") + e.what());
  }
  return o;
}

std::string reference_tag(const RenderCliOptions& o) {
  std::string tag;
  for (const RenderOptionRow& row : kRows) {
    if (!row.tag || option_is_default(row, o)) continue;
    const std::string part = row.tag(option_text(row, o));
    if (!part.empty()) tag += (tag.empty() ? "" : "_") + part;
  }
  return tag;
}

std::string settings_summary(const Scene& scene, const RenderSettings& settings) {
  std::string s;
  for (const RenderOptionRow& row : kRows)
    if (row.effective)
      s += (s.empty() ? "" : " ") + std::string(row.key) + "=" + row.effective(scene, settings);
  return s;
}

void refuse_unread_options(const RenderCliOptions& o, Backend backend) {
  const bool only = o.backend == backend_name(backend);
  for (const RenderOptionRow& row : kRows) {
    const std::string flag = first_name(row.flag);
    if (row.reach == OptionReach::kCpuBeyondDefault && backend == Backend::kGpu &&
        !option_is_default(row, o))
      throw SettingRefused(flag + " " + option_text(row, o) + ": the GPU backend renders only " +
                           flag + " " + option_text(row, RenderCliOptions{}) +
                           "; use --backend cpu");
    if (!only || !o.given.count(row.key)) continue;
    if (row.reach == OptionReach::kCpu && backend == Backend::kGpu)
      throw SettingRefused(flag + " does not apply to --backend gpu (a CPU option)");
    if (row.reach == OptionReach::kGpu && backend == Backend::kCpu)
      throw SettingRefused(flag + " does not apply to --backend cpu (a GPU switch)");
  }
}

}  // namespace reyes
