#include "render_cli.h"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "reyes/scene/rib_parser.h"
#ifdef REYES_HAVE_GPU
#include "reyes/gpu/gpu_renderer.h"
#endif

namespace reyes {

void add_render_cli_options(CLI::App* app, RenderCliOptions& o, bool with_backend) {
  app->add_option("--resolution", o.resolution, "Image size WxH (overrides Format)");
  app->add_option("--spp", o.spp, "Samples per pixel (overrides PixelSamples)")
      ->check(CLI::Range(1, 1024));
  app->add_option("--shading-rate", o.shading_rate,
                  "Micropolygon area in pixels (overrides ShadingRate)")
      ->check(CLI::PositiveNumber);
  app->add_option("--threads", o.threads, "CPU worker threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--precision", o.precision, "Scalar type of the reference geometry pipeline")
      ->check(CLI::IsMember({"float", "double"}))
      ->capture_default_str();
  app->add_option("--raster", o.raster,
                  "bbox: precise bounding-box sampling; nearest: fast nearest-neighbour fill")
      ->check(CLI::IsMember({"bbox", "nearest"}))
      ->capture_default_str();
  app->add_option("--sampler", o.sampler,
                  "Time/lens pattern across pixels: coherent, random or repetitive")
      ->check(CLI::IsMember({"coherent", "random", "repetitive"}))
      ->capture_default_str();
  app->add_option("--seed", o.seed, "Seed of the sample-position hash")->capture_default_str();
  if (with_backend) {
    app->add_option("--backend", o.backend, "cpu (reference) or gpu (CUDA megakernel)")
        ->check(CLI::IsMember({"cpu", "gpu"}))
        ->capture_default_str();
    app->add_option("--gpu-schedule", o.gpu_schedule,
                    "megakernel (persistent, queues) or multipass (kernel per stage baseline)")
        ->check(CLI::IsMember({"megakernel", "multipass"}))
        ->capture_default_str();
  }
  app->add_flag("--quiet,-q", o.quiet, "No progress or summary on stderr");
}

void strata_for_spp(int spp, int& sx, int& sy) {
  int x = int(std::floor(std::sqrt(double(spp))));
  while (x > 1 && spp % x != 0) --x;
  sx = x;
  sy = spp / x;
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
  update_camera(opt);
}

Scene load_scene(const std::string& path, const RenderCliOptions& o) {
  RibParseOptions po;
  po.warnings = o.quiet ? nullptr : &std::cerr;
  Scene scene = parse_rib_file(path, po);
  apply_overrides(scene, o);
  return scene;
}

bool load_scene_or_report(const std::string& path, const RenderCliOptions& o, const char* command,
                          Scene& scene) {
  try {
    scene = load_scene(path, o);
    return true;
  } catch (const RibError& e) {
    std::cerr << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "reyes " << command << ": " << e.what() << "\n";
  }
  return false;
}

RenderSettings render_settings_from(const RenderCliOptions& o) {
  RenderSettings s;
  s.precision = o.precision == "double" ? Precision::kDouble : Precision::kFloat;
  s.threads = o.threads;
  s.rasterizer = o.raster == "nearest" ? Rasterizer::kNearest : Rasterizer::kBoundingBox;
  s.seed = o.seed;
  s.time_lens = o.sampler == "coherent"     ? TimeLensStrategy::kCoherent
                : o.sampler == "repetitive" ? TimeLensStrategy::kRepetitive
                                            : TimeLensStrategy::kRandom;
  return s;
}

void attach_progress(RenderSettings& settings, bool quiet) {
  if (quiet) return;
  auto start =
      std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  settings.progress = [start](const char* stage, double fraction) {
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - *start).count();
    std::fprintf(stderr, "[reyes %7.2fs] %3d%%  %s\n", s, int(fraction * 100 + 0.5), stage);
  };
}

FrameOutput render_with_backend(const Scene& scene, const RenderSettings& settings,
                                const RenderCliOptions& o, GpuRunReport* gpu_report) {
  if (o.backend == "cpu") return render_cpu(scene, settings);
#ifdef REYES_HAVE_GPU
  std::string reason;
  if (!gpu::device_available(&reason))
    throw std::runtime_error("--backend gpu: no usable CUDA device: " + reason);
  gpu::GpuSettings gs;
  gs.schedule =
      o.gpu_schedule == "multipass" ? gpu::Schedule::kMultipass : gpu::Schedule::kMegakernel;
  gpu::GpuFrameTimings timings;
  FrameOutput out = gpu::render_gpu(scene, settings, gs, &timings);
  if (gpu_report) {
    gpu_report->device = gpu::device_name();
    gpu_report->frame_ms = timings.frame_ms;
    gpu_report->stage_ms = timings.stage_ms;
    gpu_report->counters = timings.counters;
  }
  return out;
#else
  (void)gpu_report;
  throw std::runtime_error(
      "--backend gpu: this build has no GPU backend (configure with nvcc available, "
      "REYES_ENABLE_CUDA=ON)");
#endif
}

}  // namespace reyes
