// `reyes sweep`: the speed/accuracy trade of a scene over a grid of settings (sweep.h), run
// here point after point or as a Slurm job array; `--extremes` for float against double on
// generated scenes at numerical extremes (extremes.h).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "render_cli.h"
#include "render_option_table.h"
#include "reyes/backend/render.h"
#include "reyes/compare/commands.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/compare/extremes.h"
#include "reyes/compare/report_files.h"
#include "reyes/compare/slurm.h"
#include "reyes/compare/sweep.h"
#include "reyes/compare/sweep_axes.h"
#include "reyes/frame/frame_setup.h"

namespace reyes {

namespace {

namespace fs = std::filesystem;

struct SweepArgs {
  std::string scene, report, reference, scheduler = "local";
  std::vector<std::string> axes, sbatch_args;
  int frames = 3;
  bool wait = false, assemble = false, extremes = false, run_reference = false;
  int run_point = -1;
  std::string command_line;
  RenderCliOptions render;
};

// render_frame, with a refused setting reported as "not applicable" for the point.
FrameOutput render_for_sweep(const Scene& scene, const RenderSettings& settings) {
  try {
    return render_frame(scene, settings);
  } catch (const SettingRefused& e) {
    throw SweepPointNotApplicable(e.what());
  }
}

// report_error, but an output that cannot be written is 73 (the report directory is the
// sweep's output), not an internal error.
int sweep_error(const std::exception& e) {
  if (dynamic_cast<const ReportWriteError*>(&e) || dynamic_cast<const fs::filesystem_error*>(&e)) {
    std::cerr << "reyes sweep: cannot write the report: " << e.what() << "\n";
    return kExitCannotWrite;
  }
  return report_error("sweep", e);
}

SweepProgress progress_printer(bool quiet) {
  if (quiet) return nullptr;
  return [](const std::string& line) { std::cerr << "[sweep] " << line << "\n"; };
}

// The plan from the command line; throws std::invalid_argument for a bad --axis.
SweepPlan make_plan(const SweepArgs& a, const Scene& scene) {
  SweepPlan plan;
  plan.scene_path = fs::absolute(a.scene).lexically_normal().string();
  plan.scene_digest = file_digest(plan.scene_path);
  // Every option that reaches the renderer, defaults included: a Slurm job rebuilds the
  // options from it, and the points are cached under it, so a changed setting renders anew.
  plan.render_options = options_to_json(a.render, OptionSet::kReachesRenderer);
  plan.overrides = plan.render_options.dump();
  plan.frames = a.frames;
  plan.backends = backends_of(a.render.backend);
  std::vector<SweepAxisValues> axes;
  for (const std::string& spec : a.axes) axes.push_back(parse_axis_spec(spec));
  plan.axes =
      normalise_axes(axes.empty() ? default_sweep_axes(frame_motion(scene).sampled_3d()) : axes);
  if (!a.reference.empty())
    plan.reference_file = fs::absolute(a.reference).lexically_normal().string();
  plan.points = expand_sweep(plan.axes, plan.backends);
  plan.command = a.command_line;
  return plan;
}

// A plan's scene, options and per-backend settings, as the first run or a Slurm job sees them.
struct PlanContext {
  SweepPlan plan;
  RenderCliOptions options;
  Scene scene;
};

int load_context(const std::string& dir, bool quiet, PlanContext& c) {
  try {
    c.plan = read_plan(dir);
  } catch (const std::exception& e) {
    std::cerr << "reyes sweep: " << e.what() << "\n";
    return kExitNoInput;
  }
  try {
    c.options = options_from_json(c.plan.render_options);
  } catch (const std::exception& e) {
    std::cerr << "reyes sweep: " << dir << "/plan.json: " << e.what() << "\n";
    return kExitBadInput;
  }
  c.options.quiet = quiet;
  return load_scene_or_report(c.plan.scene_path, c.options, "sweep", c.scene);
}

int run_reference_job(const PlanContext& c, const std::string& dir, bool quiet) {
  try {
    prepare_reference(c.plan, c.scene, render_settings_for(c.options, Backend::kCpu),
                      render_for_sweep, dir, progress_printer(quiet));
  } catch (const std::exception& e) {
    return sweep_error(e);
  }
  return kExitOk;
}

std::string point_summary(const SweepPointResult& r) {
  if (r.status != "ok") return r.status + ": " + r.message;
  char b[200];
  std::snprintf(b, sizeof b, "%.1f ms, RMSE %.4g, PSNR %.2f dB, SSIM %.4f", r.median_ms,
                r.error.rmse, r.error.psnr, r.error.ssim);
  return b + std::string(r.cached ? " (cached)" : "");
}

int run_points(const PlanContext& c, const std::string& dir, const std::vector<size_t>& which,
               bool quiet) {
  Image reference;
  try {
    reference = read_prepared_reference(c.plan, dir);
  } catch (const std::exception& e) {
    std::cerr << "reyes sweep: " << e.what() << "\n";
    return kExitNoInput;
  }
  for (size_t k = 0; k < which.size(); ++k) {
    const size_t i = which[k];
    SweepPointResult r;
    try {
      const RenderSettings base = render_settings_for(c.options, c.plan.points[i].backend);
      r = run_sweep_point(c.plan, i, c.scene, base, reference, render_for_sweep, dir);
    } catch (const SettingRefused& e) {
      // A command-line setting this point's backend refuses (--precision double with --backend
      // both): the point is not applicable, never rendered with the setting dropped.
      r = record_sweep_point_not_applicable(c.plan, i, e.what(), dir);
    }
    if (!quiet)
      std::fprintf(stderr, "[sweep %zu/%zu] %s: %s\n", k + 1, which.size(), r.point.label().c_str(),
                   point_summary(r).c_str());
  }
  return kExitOk;
}

int assemble(const SweepArgs& a) {
  nlohmann::json report;
  try {
    report = assemble_sweep_report(a.report);
  } catch (const std::exception& e) {
    std::cerr << "reyes sweep: cannot assemble the report: " << e.what() << "\n";
    return kExitCannotWrite;
  }
  const nlohmann::json& counts = report["counts"];
  std::printf("sweep: %zu points (", report["points"].size());
  bool first = true;
  for (const auto& [status, n] : counts.items())
    std::printf("%s%d %s", first ? "" : ", ", n.get<int>(), status.c_str()), first = false;
  std::printf("); report in %s/report.html, points.csv, report.json\n", a.report.c_str());
  // Every point measured: 0; some failed or never ran: warn (1), the report says which.
  const int bad = counts.value("failed", 0) + counts.value("missing", 0);
  return bad ? kExitWarn : kExitOk;
}

int submit_to_slurm(const SweepArgs& a, const SweepPlan& plan) {
  std::string reason;
  if (!slurm_available(&reason)) {
    std::cerr << "reyes sweep: --scheduler slurm: " << reason << "\n";
    return kExitUnavailable;
  }
  const std::string dir = fs::absolute(a.report).lexically_normal().string();
  fs::create_directories(fs::path(dir) / "slurm");
  const std::string exe = shell_quote(current_executable());
  const std::string base = exe + " sweep --report " + shell_quote(dir);
  std::string pending;  // the points a job must render: not cached already
  for (size_t i = 0; i < plan.points.size(); ++i)
    if (!cached_sweep_point(plan, i, dir))
      pending += (pending.empty() ? "" : ",") + std::to_string(i);
  try {
    const auto job = [&](const std::string& name, const std::string& args,
                         const std::string& output) {
      SlurmJob j;
      j.name = name;
      j.command = base + " " + args;
      j.output = dir + "/slurm/" + output;
      j.workdir = dir;
      j.extra = a.sbatch_args;
      return j;
    };
    const std::string ref_id =
        submit_slurm_job(job("reyes-sweep-reference", "--run-reference", "reference-%j.out"));
    std::vector<std::string> before = {ref_id};
    if (!pending.empty()) {
      SlurmJob points =
          job("reyes-sweep-point", "--run-point \"$SLURM_ARRAY_TASK_ID\"", "point-%a.out");
      points.array = pending;
      points.after = {ref_id};  // afterok: no point runs without its reference
      before = {submit_slurm_job(points)};
    }
    std::fprintf(stderr, "[sweep] submitted: reference job %s, %s\n", ref_id.c_str(),
                 pending.empty() ? "every point cached"
                                 : ("points array " + before[0] + " [" + pending + "]").c_str());
    SlurmJob report = job("reyes-sweep-report", "--assemble", "assemble-%j.out");
    report.after = before;
    report.after_any = true;  // assemble whatever became of the points: failures are listed
    report.wait = a.wait;
    const std::string report_id = submit_slurm_job(report);
    if (!a.wait) {
      std::printf(
          "submitted; job %s assembles %s/report.html when the points are done (squeue to watch)\n",
          report_id.c_str(), dir.c_str());
      return kExitOk;
    }
  } catch (const SlurmJobExited&) {
    // The assembling job exits 1 when a point failed: the summary below says which.
  } catch (const SlurmError& e) {
    std::cerr << "reyes sweep: " << e.what() << "\n";
    return kExitUnavailable;
  }
  SweepArgs local = a;
  local.report = dir;
  return assemble(local);
}

int run_extremes_report(const SweepArgs& a) {
  if (!a.scene.empty() || !a.axes.empty() || a.scheduler != "local") {
    std::cerr << "reyes sweep --extremes: the scenes are generated; no SCENE, --axis or "
                 "--scheduler\n";
    return kExitUsage;
  }
  nlohmann::json report;
  try {
    report = run_extremes(a.report, a.render.threads, render_frame,
                          progress_printer(a.render.quiet), a.command_line);
  } catch (const std::exception& e) {
    return sweep_error(e);
  }
  for (const auto& f : report["families"]) {
    std::printf("%-14s breakdown: %s\n", f["name"].get<std::string>().c_str(),
                f["breakdown"].is_null() ? "none in the range" : f["breakdown"].dump().c_str());
  }
  std::printf("report in %s/extremes.html, extremes.json\n", a.report.c_str());
  return kExitOk;
}

// The command that reproduces this sweep, for the report.
std::string reproduce_command(const SweepArgs& a) {
  std::string s = "reyes sweep";
  if (a.extremes) s += " --extremes";
  if (!a.scene.empty()) s += " " + shell_quote(a.scene);
  for (const std::string& axis : a.axes) s += " --axis " + shell_quote(axis);
  if (!a.reference.empty()) s += " --reference " + shell_quote(a.reference);
  if (a.frames != 3) s += " --frames " + std::to_string(a.frames);
  const std::string options = option_command_text(a.render, OptionSet::kReachesRenderer);
  if (!options.empty()) s += " " + options;
  return s + " --report " + shell_quote(a.report);
}

int run_sweep(SweepArgs a) {
  if (a.command_line.empty()) a.command_line = reproduce_command(a);
  if (a.extremes) return run_extremes_report(a);
  if (a.run_reference || a.run_point >= 0) {
    PlanContext c;
    if (int rc = load_context(a.report, a.render.quiet, c)) return rc;
    if (a.run_reference) return run_reference_job(c, a.report, a.render.quiet);
    if (size_t(a.run_point) >= c.plan.points.size()) {
      std::cerr << "reyes sweep: --run-point " << a.run_point << ": the plan has "
                << c.plan.points.size() << " points\n";
      return kExitUsage;
    }
    return run_points(c, a.report, {size_t(a.run_point)}, a.render.quiet);
  }
  if (a.assemble) return assemble(a);
  if (a.scene.empty()) {
    std::cerr << "reyes sweep: a SCENE.rib is needed (or --extremes, or --assemble)\n";
    return kExitUsage;
  }
  PlanContext c;
  c.options = a.render;
  if (int rc = load_scene_or_report(a.scene, a.render, "sweep", c.scene)) return rc;
  try {
    c.plan = make_plan(a, c.scene);
  } catch (const std::exception& e) {
    return report_error("sweep", e);
  }
  try {
    for (Backend b : c.plan.backends) {
      std::string reason;
      if (!backend_available(b, &reason, a.render.gpu_device))
        throw BackendUnavailable(std::string("--backend ") + backend_name(b) + ": " + reason);
    }
    write_plan(a.report, c.plan);
  } catch (const std::exception& e) {
    return sweep_error(e);
  }
  if (!a.render.quiet)
    std::fprintf(stderr,
                 "[sweep] %zu points (%zu axes x %zu backends), %d frames each, report in %s\n",
                 c.plan.points.size(), c.plan.axes.size(), c.plan.backends.size(), c.plan.frames,
                 a.report.c_str());
  if (a.scheduler == "slurm") return submit_to_slurm(a, c.plan);
  if (int rc = run_reference_job(c, a.report, a.render.quiet)) return rc;
  std::vector<size_t> all(c.plan.points.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  if (int rc = run_points(c, a.report, all, a.render.quiet)) return rc;
  return assemble(a);
}

}  // namespace

Command add_sweep_command(CLI::App& parent) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* app = parent.add_subcommand(
      "sweep",
      "Measure the speed/accuracy trade of a scene: render every combination of the --axis\n"
      "values (default: shading_rate=4,1,0.25 x spp=1,4,16 x raster=bbox,nearest), each point N\n"
      "frames (median time; CPU wall clock, GPU CUDA events), and compare it with a converged\n"
      "reference (rendered once: " +
          reference_settings_text() +
          "; or --reference).\n"
          "Writes DIR/report.html (time-vs-error plots with the Pareto front, thumbnails and "
          "error\n"
          "heatmaps), points.csv and report.json. Points are cached in DIR: a rerun continues "
          "where\n"
          "it stopped; a point that fails is reported, not fatal (exit 1 when any did).\n"
          "--extremes: float against double on generated scenes at numerical extremes "
          "instead.\n\n" +
          sweep_axes_help());
  app->add_option("scene", a->scene, "RIB file (not with --extremes)");
  app->add_option("--report", a->report, "Report directory (also the point cache)")->required();
  app->add_option("--axis", a->axes, "NAME=V1,V2,... (repeat for more axes; see below)");
  app->add_option("--reference", a->reference,
                  "Converged reference EXR to compare against instead of rendering one");
  app->add_option("--frames", a->frames, "Timed frames a point (the median is reported)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app->add_option("--scheduler", a->scheduler,
                  "local: run here; slurm: submit the points as a job array (sbatch), the report "
                  "assembled by a job that waits for them")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  app->add_flag("--wait", a->wait, "With --scheduler slurm: return when the report is assembled");
  app->add_option(
      "--sbatch-arg", a->sbatch_args,
      "An extra sbatch argument for every job (repeat), e.g. --sbatch-arg=--partition=gpu");
  app->add_flag("--assemble", a->assemble,
                "Rebuild report.html, points.csv and report.json from the points in DIR");
  app->add_flag("--extremes", a->extremes,
                "Float against double on generated scenes: far translation, tiny and huge patches, "
                "extreme shading rates, grazing angles, near-plane crossings");
  app->add_flag("--run-reference", a->run_reference, "(Slurm jobs) prepare DIR's reference")
      ->group("");
  app->add_option("--run-point", a->run_point, "(Slurm jobs) render point K of DIR's plan")
      ->group("");
  add_render_cli_options(app, a->render);
  add_backend_option(app, a->render, true);
  add_gpu_cli_options(app, a->render, true);
  return {app, [a] { return run_sweep(*a); }};
}

}  // namespace reyes
