// `reyes verify SCENE.rib`: every check on one scene, with report.json and report.html.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "render_cli.h"
#include "reyes/backend/render.h"
#include "reyes/compare/commands.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/compare/verify.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {

namespace {

struct VerifyArgs {
  std::string scene, report = "out/verify", ref_dir, expect;
  bool no_drift = false, no_physical = false, write_reference = false;
  int tessellation = 32;
  RenderCliOptions render;
};

std::string overrides_text(const RenderCliOptions& o) {
  std::string s;
  if (!o.resolution.empty()) s += " --resolution " + o.resolution;
  if (o.spp) s += " --spp " + std::to_string(o.spp);
  if (o.shading_rate > 0) s += " --shading-rate " + std::to_string(o.shading_rate);
  if (o.precision != "float") s += " --precision " + o.precision;
  if (o.raster != "bbox") s += " --raster " + o.raster;
  if (o.sampler != "random") s += " --sampler " + o.sampler;
  if (o.seed) s += " --seed " + std::to_string(o.seed);
  return s.empty() ? s : s.substr(1);
}

// The name a reference made at these overrides carries: "" without any, else e.g.
// "256x256_spp4" (resolution, spp, shading rate, precision, rasterizer, sampler, seed).
std::string reference_tag(const RenderCliOptions& o) {
  std::vector<std::string> parts;
  if (!o.resolution.empty()) parts.push_back(o.resolution);
  if (o.spp) parts.push_back("spp" + std::to_string(o.spp));
  if (o.shading_rate > 0) {
    char b[32];
    std::snprintf(b, sizeof b, "sr%g", double(o.shading_rate));
    parts.push_back(b);
  }
  if (o.precision != "float") parts.push_back(o.precision);
  if (o.raster != "bbox") parts.push_back(o.raster);
  if (o.sampler != "random") parts.push_back(o.sampler);
  if (o.seed) parts.push_back("seed" + std::to_string(o.seed));
  std::string tag;
  for (const std::string& p : parts) tag += (tag.empty() ? "" : "_") + p;
  return tag;
}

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
  opt.overrides = overrides_text(a.render);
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
      check_settings(opt.renders.back());
      std::string reason;
      if (!backend_available(b, &reason, opt.renders.back().gpu.device))
        throw BackendUnavailable(std::string("--backend ") + backend_name(b) + ": " + reason);
    }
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

}  // namespace

Command add_verify_command(CLI::App& parent) {
  auto a = std::make_shared<VerifyArgs>();
  CLI::App* app = parent.add_subcommand(
      "verify",
      "Render a scene with dumps and run every check: the Embree oracle per backend, the\n"
      "scene's expectations (<stem>.expect.json), dump-diff between backends, image metrics\n"
      "against the reference made at the same settings (<scene dir>/ref/<stem>[@tag].exr),\n"
      "float-vs-double drift. Writes DIR/report.json and DIR/report.html. Exit status: the\n"
      "worst verdict (0 pass, 1 warn, 2 fail), or an error code of the table in 'reyes --help'.");
  app->add_option("scene", a->scene, "RIB file")->required();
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
  return {app, [a] { return run_verify_command(*a); }};
}

}  // namespace reyes
