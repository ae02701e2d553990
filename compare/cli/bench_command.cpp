// `reyes bench`: times frames of a scene on the CPU reference and the GPU (megakernel and the
// multipass baseline) in one run, and sets the GPU frame against its bandwidth floor.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "output_paths.h"
#include "render_cli.h"
#include "render_option_table.h"
#include "reyes/backend/render.h"
#include "reyes/compare/commands.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/compare/stats_json.h"
#include "reyes/frame/frame_setup.h"

namespace reyes {

namespace {

struct BenchArgs {
  std::string scene, json_file, gpu_schedule = "both";
  int frames = 20, warmup = 3, cpu_frames = 3;
  RenderCliOptions render;
};

struct Series {
  std::string name;  // cpu, gpu-megakernel, gpu-multipass
  std::vector<double> ms;
  std::map<std::string, std::vector<double>> stage_ms;
  std::map<std::string, uint64_t> counters;
  RenderStats stats;
  double median() const {
    std::vector<double> v = ms;
    std::sort(v.begin(), v.end());
    return v.empty()
               ? 0
               : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
  }
  double min() const { return ms.empty() ? 0 : *std::min_element(ms.begin(), ms.end()); }
  double max() const { return ms.empty() ? 0 : *std::max_element(ms.begin(), ms.end()); }
};

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Bytes the sample buffer must move in one frame, at least (state of the count in docs):
// clear the keys (8 B/sample), one key write per covered sample in the visibility pass, the
// resolve reads the key and writes the colour (8 + 12 B per covered sample), the filter reads
// every key and each covered colour (8 B/sample + 12 B/covered), and the image is written.
double floor_bytes(const RenderStats& s, int width, int height, int channels) {
  const double samples = double(s.samples_total), covered = double(s.samples_covered);
  return samples * 8 + covered * 8 + covered * (8 + 12) + samples * 8 + covered * 12 +
         double(width) * height * channels * 4;
}

// Times `frames` frames after `warmup` untimed ones. GPU frames by their CUDA-event frame
// time (stats.frame_ms), CPU frames by wall time around the call.
Series time_frames(const Scene& scene, const RenderSettings& settings, const std::string& name,
                   int warmup, int frames) {
  Series s;
  s.name = name;
  for (int i = 0; i < warmup; ++i) render_frame(scene, settings);
  for (int i = 0; i < frames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    FrameOutput out = render_frame(scene, settings);
    const double wall =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    s.ms.push_back(settings.backend == Backend::kGpu ? out.stats.frame_ms : wall);
    for (const auto& kv : out.stats.stage_ms) s.stage_ms[kv.first].push_back(kv.second);
    s.counters = out.stats.counters;
    s.stats = out.stats;
  }
  return s;
}

// What the timing loop gathers: the series, and the GPU it ran on (none: no GPU series).
struct BenchRun {
  std::vector<Series> series;
  std::string device = "none";
  double bandwidth_gbs = 0;
};

// The run's inputs, as the JSON's header fields.
nlohmann::json bench_header_json(const BenchArgs& a, const Scene& scene) {
  nlohmann::json j;
  j["scene"] = a.scene;
  j["resolution"] = {scene.options.xres, scene.options.yres};
  j["spp"] = scene.options.pixel_samples_x * scene.options.pixel_samples_y;
  j["shading_rate"] = scene.options.shading_rate;
  j["raster"] = a.render.raster;
  j["options"] = options_to_json(a.render, OptionSet::kReachesRenderer);
  j["frames"] = a.frames;
  j["warmup"] = a.warmup;
  j["host_threads"] = std::thread::hardware_concurrency();
  return j;
}

// One series per schedule --gpu-schedule names, megakernel first.
void time_gpu_schedules(const BenchArgs& a, const Scene& scene, RenderSettings settings,
                        nlohmann::json& j, BenchRun& run) {
  std::vector<GpuSchedule> schedules;
  if (a.gpu_schedule != "multipass") schedules.push_back(GpuSchedule::kMegakernel);
  if (a.gpu_schedule != "megakernel") schedules.push_back(GpuSchedule::kMultipass);
  for (GpuSchedule sch : schedules) {
    settings.gpu.schedule = sch;
    const std::string name = std::string("gpu-") + gpu_schedule_name(sch);
    j["settings"][name] = settings_json(settings);
    run.series.push_back(time_frames(scene, settings, name, a.warmup, a.frames));
  }
}

// Times every backend --backend names. A missing GPU is skipped with a message when both
// backends were asked for, and is the run's failure when only the GPU was.
int time_backends(const BenchArgs& a, const Scene& scene, nlohmann::json& j, BenchRun& run) {
  try {
    for (Backend b : backends_of(a.render.backend)) {
      RenderSettings settings = render_settings_for(a.render, b);
      if (b == Backend::kCpu) {
        j["settings"]["cpu"] = settings_json(settings);
        run.series.push_back(time_frames(scene, settings, "cpu", 1, std::max(1, a.cpu_frames)));
        continue;
      }
      std::string reason;
      if (!backend_available(Backend::kGpu, &reason, settings.gpu.device)) {
        std::cerr << "reyes bench: --backend " << a.render.backend << ": " << reason << "\n";
        if (a.render.backend == "gpu") return kExitUnavailable;
        continue;
      }
      run.device = gpu_device_name(settings.gpu.device);
      run.bandwidth_gbs = gpu_copy_bandwidth_gbs(settings.gpu.device);
      time_gpu_schedules(a, scene, settings, j, run);
    }
  } catch (const std::exception& e) {
    return report_error("bench", e);
  }
  // GPU series first in the table, then the CPU's.
  std::stable_partition(run.series.begin(), run.series.end(),
                        [](const Series& s) { return s.name != "cpu"; });
  return kExitOk;
}

// The scene and device lines above the table (and their JSON fields).
void print_scene_header(const BenchArgs& a, const Scene& scene, const BenchRun& run,
                        nlohmann::json& j) {
  j["device"] = run.device;
  j["device_copy_bandwidth_gbs"] = run.bandwidth_gbs;
  std::printf("reyes bench %s  %dx%d  %d spp  shading rate %g  raster %s  device %s\n",
              a.scene.c_str(), scene.options.xres, scene.options.yres,
              scene.options.pixel_samples_x * scene.options.pixel_samples_y,
              scene.options.shading_rate, a.render.raster.c_str(), run.device.c_str());
  if (run.bandwidth_gbs > 0)
    std::printf("device-to-device copy bandwidth (read+write): %.1f GB/s\n", run.bandwidth_gbs);
  j["patches"] = scene.primitives.size();
  if (const SubdivisionSummary& sd = scene.subdivision; sd.meshes > 0) {
    std::printf(
        "patches %zu; subdivision: %llu meshes -> %llu patches (%llu exact, %llu fitted), "
        "levels up to %d, largest fit error %.3g of a mesh's size\n",
        scene.primitives.size(), (unsigned long long)sd.meshes, (unsigned long long)sd.patches,
        (unsigned long long)sd.exact, (unsigned long long)sd.fitted, sd.max_level,
        sd.worst_fit_relative);
    j["subdivision"] = {{"meshes", sd.meshes},       {"patches", sd.patches},
                        {"exact", sd.exact},         {"fitted", sd.fitted},
                        {"max_level", sd.max_level}, {"worst_fit_relative", sd.worst_fit_relative}};
  }
}

// A series' figures of merit, from its median frame.
struct SeriesFigures {
  double median_ms = 0;
  double mpolys_per_s = 0;               // millions of micropolygons per second
  double gsamples_per_s = 0;             // billions of samples per second
  double floor_bytes = 0, floor_ms = 0;  // floor_ms 0: no measured bandwidth
  bool gpu = false;
};

SeriesFigures figures_of(const Series& s, int width, int height, double bandwidth_gbs) {
  SeriesFigures f;
  f.median_ms = s.median();
  const double med = f.median_ms;
  f.mpolys_per_s = med > 0 ? double(s.stats.micropolygons) / (med * 1e-3) / 1e6 : 0;
  f.gsamples_per_s = med > 0 ? double(s.stats.samples_total) / (med * 1e-3) / 1e9 : 0;
  f.floor_bytes = floor_bytes(s.stats, width, height, 5);
  f.floor_ms = bandwidth_gbs > 0 ? f.floor_bytes / (bandwidth_gbs * 1e9) * 1e3 : 0;
  f.gpu = s.name != "cpu";
  return f;
}

void print_series_row(const Series& s, const SeriesFigures& f) {
  std::printf("%-16s %6zu %10.3f %10.3f %10.3f %12.1f %12.2f %10.3f %8.2f\n", s.name.c_str(),
              s.ms.size(), f.median_ms, s.min(), s.max(), f.mpolys_per_s, f.gsamples_per_s,
              f.gpu ? f.floor_ms : 0.0, f.gpu && f.floor_ms > 0 ? f.median_ms / f.floor_ms : 0.0);
}

nlohmann::json series_json(const Series& s, const SeriesFigures& f) {
  nlohmann::json js;
  js["frames_ms"] = s.ms;
  js["median_ms"] = f.median_ms;
  js["min_ms"] = s.min();
  js["max_ms"] = s.max();
  js["micropolygons"] = s.stats.micropolygons;
  js["grids"] = s.stats.grids;
  js["samples_total"] = s.stats.samples_total;
  js["samples_tested"] = s.stats.samples_tested;
  js["samples_covered"] = s.stats.samples_covered;
  js["samples_hit"] = s.stats.samples_hit;
  js["sample_test_efficiency"] = sample_test_efficiency(s.stats);
  js["micropolygons_per_s"] = f.mpolys_per_s * 1e6;
  js["samples_per_s"] = f.gsamples_per_s * 1e9;
  js["max_split_depth"] = s.stats.max_split_depth;
  for (const auto& kv : s.stage_ms) js["stage_median_ms"][kv.first] = median_of(kv.second);
  if (f.gpu) {
    js["floor_bytes"] = f.floor_bytes;
    js["floor_ms"] = f.floor_ms;
    js["ratio_to_floor"] = f.floor_ms > 0 ? f.median_ms / f.floor_ms : 0;
    js["counters"] = s.counters;
  }
  return js;
}

// The table, one row per series; returns each series' median frame time by name.
std::map<std::string, double> print_series_table(const BenchRun& run, int width, int height,
                                                 nlohmann::json& j) {
  std::printf("%-16s %6s %10s %10s %10s %12s %12s %10s %8s\n", "backend", "frames", "median ms",
              "min ms", "max ms", "Mmicropoly/s", "Gsamples/s", "floor ms", "x floor");
  std::map<std::string, double> median_ms;
  for (const Series& s : run.series) {
    const SeriesFigures f = figures_of(s, width, height, run.bandwidth_gbs);
    print_series_row(s, f);
    j["results"][s.name] = series_json(s, f);
    median_ms[s.name] = f.median_ms;
  }
  // Covered tests over tests: what share of the rasterizer's sample tests found coverage.
  std::printf("sample-test efficiency:");
  for (const Series& s : run.series)
    std::printf(" %s %.2f %%", s.name.c_str(), 100.0 * sample_test_efficiency(s.stats));
  std::printf("\n");
  return median_ms;
}

void print_gpu_stages_and_counters(const std::vector<Series>& series) {
  for (const Series& s : series) {
    if (s.name == "cpu") continue;
    std::printf("%s stages (median ms):", s.name.c_str());
    for (const auto& kv : s.stage_ms)
      std::printf(" %s %.3f", kv.first.c_str(), median_of(kv.second));
    std::printf("\n%s counters:", s.name.c_str());
    for (const auto& kv : s.counters)
      std::printf(" %s=%llu", kv.first.c_str(), (unsigned long long)kv.second);
    std::printf("\n");
  }
}

// The speed-ups the run can state: GPU over the CPU reference, multipass over megakernel.
void print_speedups(const std::map<std::string, double>& median_ms, nlohmann::json& j) {
  auto median_of_series = [&](const char* name) {
    const auto it = median_ms.find(name);
    return it == median_ms.end() ? 0.0 : it->second;
  };
  const double cpu_ms = median_of_series("cpu"), mk_ms = median_of_series("gpu-megakernel"),
               mp_ms = median_of_series("gpu-multipass");
  if (cpu_ms > 0 && mk_ms > 0) {
    std::printf("speedup gpu-megakernel vs cpu reference (%u host threads): %.1fx\n",
                std::thread::hardware_concurrency(), cpu_ms / mk_ms);
    j["speedup_gpu_vs_cpu"] = cpu_ms / mk_ms;
  }
  if (mk_ms > 0 && mp_ms > 0) {
    std::printf("multipass / megakernel frame time: %.2f\n", mp_ms / mk_ms);
    j["multipass_over_megakernel"] = mp_ms / mk_ms;
  }
}

int write_bench_json(const std::string& path, const nlohmann::json& j) {
  if (path.empty()) return kExitOk;
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) {
    std::cerr << "reyes bench: cannot write " << path << "\n";
    return kExitCannotWrite;
  }
  return kExitOk;
}

int run_bench(const BenchArgs& a) {
  Scene scene;
  if (int rc = load_scene_or_report(a.scene, a.render, "bench", scene)) return rc;
  if (int rc = prepare_outputs("bench", {{a.json_file, "--json", OutputKind::kJson}})) return rc;
  nlohmann::json j = bench_header_json(a, scene);
  BenchRun run;
  if (int rc = time_backends(a, scene, j, run)) return rc;
  print_scene_header(a, scene, run, j);
  const std::map<std::string, double> median_ms =
      print_series_table(run, scene.options.xres, scene.options.yres, j);
  print_gpu_stages_and_counters(run.series);
  print_speedups(median_ms, j);
  return write_bench_json(a.json_file, j);
}

}  // namespace

Command add_bench_command(CLI::App& parent) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* app = parent.add_subcommand(
      "bench",
      "Time frames of a scene: CPU reference, GPU megakernel and the GPU multipass baseline,\n"
      "in one run (warm-up, then N frames; GPU frames timed with CUDA events from patches on\n"
      "the device to the resolved image on the device). Reports median/min/max, micropolygons\n"
      "and samples per second, and the frame's bandwidth floor over the measured device\n"
      "copy bandwidth.");
  app->add_option("scene", args->scene, "RIB file")->required();
  app->add_option("--gpu-schedule", args->gpu_schedule, "megakernel, multipass or both")
      ->check(CLI::IsMember({"megakernel", "multipass", "both"}))
      ->capture_default_str();
  app->add_option("--frames", args->frames, "Timed GPU frames")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app->add_option("--warmup", args->warmup, "Untimed GPU frames first")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  app->add_option("--cpu-frames", args->cpu_frames,
                  "Timed CPU reference frames (after one warm-up)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app->add_option("--json", args->json_file, "Write the results as JSON");
  add_render_cli_options(app, args->render);
  args->render.backend = "both";
  add_backend_option(app, args->render, true);
  add_gpu_cli_options(app, args->render, false);
  return {app, [args] { return run_bench(*args); }};
}

}  // namespace reyes
