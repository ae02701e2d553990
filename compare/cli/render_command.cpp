// `reyes render`: the main job. Renders a RIB scene to an RGBA+Z EXR (and a PNG preview).
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "output_paths.h"
#include "render_cli.h"
#include "render_option_table.h"
#include "reyes/backend/render.h"
#include "reyes/compare/commands.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/compare/frame_warnings.h"
#include "reyes/compare/rasterizer_soundness.h"
#include "reyes/compare/stats_json.h"
#include "reyes/frame/resource_limits.h"
#include "reyes/io/dump.h"
#include "reyes/io/image_io.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {

namespace {

struct RenderArgs {
  std::string scene, output, png, dump_dir, stats_file;
  bool half = false, moments = false;
  RenderCliOptions render;
};

// The default output: the scene's Display name with an .exr extension, else <scene>.exr.
std::string default_output(const Scene& scene, const std::string& scene_path) {
  std::filesystem::path p = scene.options.display_name.empty()
                                ? std::filesystem::path(scene_path).filename()
                                : std::filesystem::path(scene.options.display_name);
  p.replace_extension(".exr");
  return p.string();
}

size_t count_non_finite(const Image& image) {
  size_t n = 0;
  for (float v : image.data) n += !std::isfinite(v) && v != 3.40282347e38f;
  return n;
}

// Refuses what the output format cannot hold, before rendering.
int check_output_format(const RenderArgs& a, const std::string& output) {
  if (!has_extension(output, ".png")) return kExitOk;
  const char* lost = a.half ? "--half" : a.moments ? "--moments" : nullptr;
  if (!lost) return kExitOk;
  std::cerr << "reyes render: " << lost << " needs an EXR output; -o " << output
            << " is an 8-bit PNG\n";
  return kExitUsage;
}

nlohmann::json stats_json(const RenderArgs& a, const Scene& scene, const RenderSettings& settings,
                          const FrameOutput& frame) {
  nlohmann::json j = stats_to_json(frame.stats);
  j["scene"] = a.scene;
  j["backend"] = backend_name(settings.backend);
  j["resolution"] = {scene.options.xres, scene.options.yres};
  j["settings"] = settings_json(settings);
  j["options"] = options_to_json(a.render, OptionSet::kReachesRenderer);
  j["warnings"] = warnings_to_json(frame_warnings(scene, &frame.stats));
  return j;
}

void print_summary(const RenderArgs& a, const Scene& scene, const FrameOutput& frame,
                   const std::string& output) {
  const RenderStats& s = frame.stats;
  std::fprintf(stderr,
               "[reyes] %dx%d, %llu patches -> %llu grids, %llu micropolygons, %llu/%llu "
               "samples covered, %.1f ms\n",
               scene.options.xres, scene.options.yres, (unsigned long long)s.patches_in,
               (unsigned long long)s.grids, (unsigned long long)s.micropolygons,
               (unsigned long long)s.samples_covered, (unsigned long long)s.samples_total,
               s.total_ms);
  std::fprintf(stderr, "[reyes] wrote %s", output.c_str());
  if (!a.png.empty()) std::fprintf(stderr, ", %s", a.png.c_str());
  if (!a.dump_dir.empty()) std::fprintf(stderr, ", dumps in %s/", a.dump_dir.c_str());
  if (!a.stats_file.empty()) std::fprintf(stderr, ", %s", a.stats_file.c_str());
  std::fprintf(stderr, "\n");
}

int run_render(const RenderArgs& a) {
  Scene scene;
  if (int rc = load_scene_or_report(a.scene, a.render, "render", scene)) return rc;
  const std::string output = a.output.empty() ? default_output(scene, a.scene) : a.output;
  FrameOutput frame;
  RenderSettings settings;
  try {
    settings = render_settings_for(a.render, backends_of(a.render.backend).front());
    settings.moments = a.moments;
    settings.keep_stage_data = !a.dump_dir.empty();
    if (int rc = check_output_format(a, output)) return rc;
    // The estimate first (nothing is created for a frame that cannot be rendered), then the
    // outputs (a bad path is found before the render, not after it).
    check_frame_resources(scene, settings);
    if (int rc = prepare_outputs("render", {{output, "-o", OutputKind::kImage},
                                            {a.png, "--png", OutputKind::kPng},
                                            {a.dump_dir, "--dump", OutputKind::kDirectory},
                                            {a.stats_file, "--stats", OutputKind::kJson}}))
      return rc;
    attach_progress(settings, a.render.quiet);
    // Printed even with -q, like every warning (-q silences progress only).
    if (const std::string w = rasterizer_soundness_warning(scene, settings); !w.empty())
      std::cerr << "reyes render: warning: " << w << "\n";
    frame = render_frame(scene, settings);
  } catch (const std::exception& e) {
    return report_error("render", e);
  }
  const std::vector<std::string> dropped = render_warning_messages(scene, frame.stats);
  for (const std::string& line : dropped) std::cerr << "reyes render: warning: " << line << "\n";
  if (a.render.strict && !dropped.empty()) {
    std::cerr << "reyes render: --strict: geometry was dropped while rendering; nothing written\n";
    return kExitBadInput;
  }
  if (size_t bad = count_non_finite(frame.image)) {
    std::cerr << "reyes render: internal error: " << bad
              << " NaN/Inf values in the image; nothing written\n";
    return kExitInternal;
  }
  frame.image.metadata["reyes:scene"] = a.scene;
  frame.image.metadata["reyes:version"] = REYES_VERSION;
  frame.image.metadata["reyes:settings"] = settings_summary(scene, settings);
  frame.image.metadata["reyes:warnings"] = warnings_metadata(frame_warnings(scene, &frame.stats));
  try {
    // The image compresses on as many threads as the CPU render ran on (all cores by default).
    set_exr_threads(settings.threads > 0 ? settings.threads
                                         : int(std::thread::hardware_concurrency()));
    if (has_extension(output, ".png"))
      write_png_preview(output, frame.image);
    else
      write_exr(output, frame.image, a.half ? ExrPixelType::kHalf : ExrPixelType::kFloat);
    if (!a.png.empty()) write_png_preview(a.png, frame.image);
    if (!a.dump_dir.empty())
      write_dump(a.dump_dir, frame.stages, settings.precision == Precision::kDouble ? 8 : 4);
    if (!a.stats_file.empty()) {
      std::ofstream out(a.stats_file);
      out << stats_json(a, scene, settings, frame).dump(2) << "\n";
      if (!out) throw std::runtime_error(a.stats_file + ": cannot write stats");
    }
  } catch (const std::exception& e) {
    std::cerr << "reyes render: " << e.what() << "\n";
    return kExitCannotWrite;
  }
  if (!a.render.quiet) print_summary(a, scene, frame, output);
  return kExitOk;
}

}  // namespace

Command add_render_command(CLI::App& parent) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* app = parent.add_subcommand(
      "render",
      "Render a RIB scene to an RGBA+Z OpenEXR image.\n"
      "Command-line options override the scene. A setting the chosen backend does not honour\n"
      "(--precision double or --threads with --backend gpu, --gpu-* with --backend cpu) is\n"
      "refused. Before rendering, the frame's memory is estimated (over --max-memory: exit 71)\n"
      "and every output path is checked. Warnings (skipped primitives and requests, geometry\n"
      "dropped while rendering) are always printed, counted in --stats and the EXR header;\n"
      "--strict makes them errors. An existing output is never left half-written.");
  app->add_option("scene", args->scene, "RIB file")->required();
  app->add_option("-o,--output", args->output,
                  "Output image: .exr (float RGBA+Z) or .png (8-bit sRGB RGBA preview); the "
                  "format follows the extension, others are refused (default: the scene's "
                  "Display name, as .exr). Parent directories are created");
  app->add_option("--png", args->png, "Also write a tonemapped sRGB PNG preview");
  app->add_flag("--half", args->half, "Store R G B A as half floats (Z stays float)");
  app->add_option("--dump", args->dump_dir,
                  "Write per-stage dumps (leaves, grids, shaded grids, samples) to DIR; see "
                  "docs/dump-format.md. Does not change the image");
  app->add_option("--stats", args->stats_file,
                  "Write per-stage counts, times and peak memory as JSON");
  app->add_flag("--moments", args->moments,
                "Add per-pixel sample moments (R.sum R.sumsq ... count) for reyes diff --welch");
  add_render_cli_options(app, args->render);
  add_backend_option(app, args->render, false);
  add_gpu_cli_options(app, args->render, true);
  return {app, [args] { return run_render(*args); }};
}

}  // namespace reyes
