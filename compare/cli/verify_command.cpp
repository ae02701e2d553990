// `reyes verify SCENE.rib...`: every check on one scene, with report.json and report.html; over
// several scenes, one report each and an index, here or as a Slurm job array.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "output_paths.h"
#include "render_cli.h"
#include "render_option_table.h"
#include "reyes/backend/render.h"
#include "reyes/compare/commands.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/compare/slurm.h"
#include "reyes/compare/verify.h"
#include "reyes/compare/verify_index.h"
#include "reyes/frame/resource_limits.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {

namespace {

struct VerifyArgs {
  std::string scene, report = "out/verify", ref_dir, expect;
  bool no_drift = false, no_physical = false, write_reference = false;
  int tessellation = 32;
  RenderCliOptions render;
  // Several scenes, or Slurm (verify_scenes below).
  std::vector<std::string> scenes;
  std::string scheduler = "local";
  std::vector<std::string> sbatch_args;
  bool wait = false, assemble_index = false;
  int run_scene = -1;
};

int run_verify_command(const VerifyArgs& a) {
  Scene scene;
  if (int rc = load_scene_or_report(a.scene, a.render, "verify", scene)) return rc;
  VerifyOptions opt;
  opt.scene_path = a.scene;
  opt.report_dir = a.report;
  opt.ref_dir = a.ref_dir;
  opt.drift = !a.no_drift;
  opt.physical = !a.no_physical;
  opt.tessellation = a.tessellation;
  opt.overrides = option_command_text(a.render, OptionSet::kChangesImage);
  opt.expect_path = a.expect;
  opt.reference_tag = reference_tag(a.render);
  opt.write_reference = a.write_reference;
  opt.regenerate_command = "reyes verify " + a.scene + (opt.overrides.empty() ? "" : " ") +
                           opt.overrides + " --backend cpu --write-reference" +
                           (a.ref_dir.empty() ? "" : " --ref-dir " + a.ref_dir);
  opt.quiet = a.render.quiet;
  Report rep;
  if (a.write_reference && a.render.backend == "gpu") {
    std::cerr << "reyes verify: --write-reference: references are CPU renders (the ground "
                 "truth); use --backend cpu or both\n";
    return kExitUsage;
  }
  try {
    opt.renders.clear();
    for (Backend b : backends_of(a.render.backend)) {
      opt.renders.push_back(render_settings_for(a.render, b));
      check_settings(scene, opt.renders.back());
      std::string reason;
      if (!backend_available(b, &reason, opt.renders.back().gpu.device))
        throw BackendUnavailable(std::string("--backend ") + backend_name(b) + ": " + reason);
    }
    for (const RenderSettings& s : opt.renders) check_frame_resources(scene, s);
    if (int rc = prepare_outputs("verify", {{a.report, "--report", OutputKind::kDirectory}}))
      return rc;
    rep = run_verify(scene, opt, render_frame);
  } catch (const std::exception& e) {
    return report_error("verify", e);
  }
  for (const ReportCheck& c : rep.checks) {
    std::printf("%-40s %-5s %s\n", c.name.c_str(), verdict_label(c.verdict), c.summary.c_str());
    if (c.kind == "render" && c.verdict == Verdict::kFail)
      std::cerr << "reyes verify: " << c.name << ": " << c.summary << "\n";
  }
  std::printf("verdict: %s; report in %s/report.html\n", verdict_label(rep.verdict()),
              a.report.c_str());
  return int(rep.verdict());
}

// The options of this run as a job re-types them (the scene and --report aside).
std::string job_options(const VerifyArgs& a) {
  std::string s = option_command_text(a.render, OptionSet::kReachesRenderer);
  const auto add = [&s](const std::string& word) { s += (s.empty() ? "" : " ") + word; };
  if (a.write_reference) add("--write-reference");
  if (!a.ref_dir.empty()) add("--ref-dir " + shell_quote(a.ref_dir));
  if (a.no_drift) add("--no-drift");
  if (a.no_physical) add("--no-physical");
  if (a.tessellation != 32) add("--tessellation " + std::to_string(a.tessellation));
  return s;
}

int assemble_index(const VerifyArgs& a) {
  nlohmann::json index;
  try {
    index = assemble_verify_index(a.report, "reyes verify " + job_options(a) + " --report " +
                                                shell_quote(a.report) + " SCENES...");
  } catch (const std::exception& e) {
    std::cerr << "reyes verify: " << e.what() << "\n";
    return kExitNoInput;
  }
  for (const auto& s : index["scenes"])
    std::printf("%-40s %s\n", s["scene"].get<std::string>().c_str(),
                s["verdict"].get<std::string>().c_str());
  std::printf("verdict: %s; index in %s/index.html\n", index["verdict"].get<std::string>().c_str(),
              a.report.c_str());
  return index["exit_status"].get<int>();
}

// Scene K of the list in DIR/scenes.json, into its folder (what a Slurm array task runs).
int run_listed_scene(const VerifyArgs& a) {
  std::vector<std::string> scenes;
  try {
    scenes = read_verify_scene_list(a.report);
  } catch (const std::exception& e) {
    std::cerr << "reyes verify: " << e.what() << "\n";
    return kExitNoInput;
  }
  if (size_t(a.run_scene) >= scenes.size()) {
    std::cerr << "reyes verify: --run-scene " << a.run_scene << ": the list has " << scenes.size()
              << " scenes\n";
    return kExitUsage;
  }
  VerifyArgs one = a;
  one.scene = scenes[size_t(a.run_scene)];
  one.report = (std::filesystem::path(a.report) / verify_scene_folders(scenes)[size_t(a.run_scene)])
                   .string();
  return run_verify_command(one);
}

int submit_scenes_to_slurm(const VerifyArgs& a) {
  std::string reason;
  if (!slurm_available(&reason)) {
    std::cerr << "reyes verify: --scheduler slurm: " << reason << "\n";
    return kExitUnavailable;
  }
  namespace fs = std::filesystem;
  const std::string dir = fs::absolute(a.report).lexically_normal().string();
  fs::create_directories(fs::path(dir) / "slurm");
  const std::string base = shell_quote(current_executable()) + " verify --report " +
                           shell_quote(dir) + " " + job_options(a);
  try {
    SlurmJob scenes;
    scenes.name = "reyes-verify-scene";
    scenes.command = base + " --run-scene \"$SLURM_ARRAY_TASK_ID\"";
    scenes.array = "0-" + std::to_string(a.scenes.size() - 1);
    scenes.output = dir + "/slurm/scene-%a.out";
    scenes.workdir = dir;
    scenes.extra = a.sbatch_args;
    const std::string array = submit_slurm_job(scenes);
    std::fprintf(stderr, "[verify] submitted %zu scenes as job array %s\n", a.scenes.size(),
                 array.c_str());
    SlurmJob index_job = scenes;
    index_job.name = "reyes-verify-index";
    index_job.command = base + " --assemble-index";
    index_job.array.clear();
    index_job.output = dir + "/slurm/index-%j.out";
    index_job.after = {array};
    index_job.after_any = true;  // whatever the scenes' verdicts (a failing scene exits 2)
    index_job.wait = a.wait;
    const std::string index = submit_slurm_job(index_job);
    if (!a.wait) {
      std::printf("submitted; job %s writes %s/index.html when the scenes are done\n",
                  index.c_str(), dir.c_str());
      return kExitOk;
    }
  } catch (const SlurmJobExited&) {
    // The index job's exit status is the worst verdict: the index below says which scenes.
  } catch (const SlurmError& e) {
    std::cerr << "reyes verify: " << e.what() << "\n";
    return kExitUnavailable;
  }
  VerifyArgs local = a;
  local.report = dir;
  return assemble_index(local);
}

int run_verify_scenes(VerifyArgs a) {
  if (a.assemble_index) return assemble_index(a);
  if (a.run_scene >= 0) return run_listed_scene(a);
  if (a.scenes.empty()) {
    std::cerr << "reyes verify: a SCENE.rib is needed\n";
    return kExitUsage;
  }
  if (a.scenes.size() > 1 && !a.expect.empty()) {
    std::cerr << "reyes verify: --expect names one scene's expectations; with several scenes "
                 "each uses its own <stem>.expect.json\n";
    return kExitUsage;
  }
  if (a.scenes.size() == 1 && a.scheduler == "local") {
    a.scene = a.scenes[0];
    return run_verify_command(a);
  }
  for (std::string& s : a.scenes) s = std::filesystem::absolute(s).lexically_normal().string();
  try {
    write_verify_scene_list(a.report, a.scenes);
  } catch (const std::exception& e) {
    std::cerr << "reyes verify: " << e.what() << "\n";
    return kExitCannotWrite;
  }
  if (a.scheduler == "slurm") return submit_scenes_to_slurm(a);
  for (size_t i = 0; i < a.scenes.size(); ++i) {
    VerifyArgs one = a;
    one.run_scene = int(i);
    const int rc = run_listed_scene(one);
    if (rc > kExitNotComparable) return rc;  // an error, not a verdict: stop here
  }
  return assemble_index(a);
}

}  // namespace

Command add_verify_command(CLI::App& parent) {
  auto a = std::make_shared<VerifyArgs>();
  CLI::App* app = parent.add_subcommand(
      "verify",
      "Render a scene with dumps and run every check: the Embree oracle per backend, the\n"
      "scene's expectations (<stem>.expect.json), dump-diff between backends, image metrics\n"
      "against the reference made at the same settings (<scene dir>/ref/<stem>[@tag].exr),\n"
      "float-vs-double drift. Writes DIR/report.json and DIR/report.html. Exit status: the\n"
      "worst verdict (0 pass, 1 warn, 2 fail), or an error code of the table in 'reyes --help'.\n"
      "Several scenes: one report each in DIR/<scene stem>/ and DIR/index.html; with\n"
      "--scheduler slurm they run as a Slurm job array and a last job writes the index.");
  app->add_option("scenes", a->scenes, "RIB file(s)");
  app->add_option("--scheduler", a->scheduler,
                  "local: run here; slurm: one job per scene (sbatch job array), then the index")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  app->add_flag("--wait", a->wait, "With --scheduler slurm: return when the index is written");
  app->add_option("--sbatch-arg", a->sbatch_args,
                  "An extra sbatch argument for every job (repeat)");
  app->add_flag("--assemble-index", a->assemble_index,
                "Write DIR/index.html from the scene reports in DIR");
  app->add_option("--run-scene", a->run_scene, "(Slurm jobs) verify scene K of DIR/scenes.json")
      ->group("");
  app->add_option("--report", a->report, "Report directory")->capture_default_str();
  app->add_option("--ref-dir", a->ref_dir,
                  "Reference images (default: <scene dir>/ref). The reference of a render is "
                  "<stem>.exr without overrides, <stem>@<tag>.exr with them (tag: e.g. "
                  "256x256_spp4), each with a .json of thresholds and settings");
  app->add_flag("--write-reference", a->write_reference,
                "Write the CPU render as the reference for these settings (only that file and "
                "its .json; references at other settings are kept), then compare as usual");
  app->add_option("--expect", a->expect,
                  "The scene's expectations (default: <scene dir>/<stem>.expect.json; see "
                  "docs/verification.md)");
  app->add_flag("--no-drift", a->no_drift, "Skip the float-vs-double drift render");
  app->add_flag("--no-physical", a->no_physical, "Skip the tessellated-surface check");
  app->add_option("--tessellation", a->tessellation, "Quads per patch side for the physical check")
      ->capture_default_str();
  add_render_cli_options(app, a->render);
  add_backend_option(app, a->render, true);
  add_gpu_cli_options(app, a->render, true);
  return {app, [a] { return run_verify_scenes(*a); }};
}

}  // namespace reyes
