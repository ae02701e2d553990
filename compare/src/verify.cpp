// `reyes verify`: every check on one scene, as a report. See verify.h, docs/verification.md.
#include "reyes/compare/verify.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "reyes/compare/dump_diff.h"
#include "reyes/compare/expectations.h"
#include "reyes/compare/frame_warnings.h"
#include "reyes/compare/heatmap.h"
#include "reyes/compare/image_metrics.h"
#include "reyes/compare/oracle.h"
#include "reyes/compare/stats_json.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/io/dump.h"
#include "reyes/io/image_io.h"

namespace reyes {

namespace {

namespace fs = std::filesystem;

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
std::string num(uint64_t v) {
  return std::to_string(v);
}

ReportImage preview(const Image& im, const std::string& label) {
  ReportImage r{label, im.width, im.height, {}};
  r.rgb.resize(size_t(im.width) * size_t(im.height) * 3);
  const int ch[3] = {im.channel_index("R"), im.channel_index("G"), im.channel_index("B")};
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int c = 0; c < 3; ++c)
        r.rgb[(size_t(y) * size_t(im.width) + size_t(x)) * 3 + size_t(c)] =
            ch[c] >= 0 ? srgb_byte(im.at(x, y, ch[c])) : 0;
  return r;
}

void add_stats(ReportCheck& c, const RenderStats& s) {
  c.metrics.push_back({"patches in", num(s.patches_in)});
  c.metrics.push_back({"splits / eye splits", num(s.splits) + " / " + num(s.eye_splits)});
  c.metrics.push_back(
      {"culled frustum / backface / eye-split dropped",
       num(s.culled_frustum) + " / " + num(s.culled_backface) + " / " + num(s.eye_split_dropped)});
  c.metrics.push_back({"grids", num(s.grids)});
  c.metrics.push_back({"micropolygons", num(s.micropolygons)});
  if (s.displaced_outside_bound)
    c.metrics.push_back({"displaced vertices outside their bound", num(s.displaced_outside_bound)});
  c.metrics.push_back(
      {"micropolygons outside guard band", num(s.micropolygons_outside_guard_band)});
  c.metrics.push_back(
      {"samples covered / total", num(s.samples_covered) + " / " + num(s.samples_total)});
  for (const auto& [stage, ms] : s.stage_ms)
    c.metrics.push_back({"time " + stage + " (ms)", num(ms)});
  c.metrics.push_back({"time total (ms)", num(s.total_ms)});
  c.metrics.push_back({"peak RSS (MiB)", num(double(s.peak_rss_bytes) / (1 << 20))});
}

void add_diff_metrics(ReportCheck& c, const DiffResult& d) {
  c.metrics.push_back({"mean abs error", num(d.mean_abs_error)});
  c.metrics.push_back({"RMSE", num(d.rmse)});
  c.metrics.push_back({"PSNR (dB)", std::isfinite(d.psnr) ? num(d.psnr) : "+inf"});
  c.metrics.push_back({"relMSE", num(d.rel_mse)});
  char b[200];
  std::snprintf(b, sizeof b, "%.6g at (%d,%d) %s: %.6g vs %.6g", d.max_abs_error, d.max_x, d.max_y,
                d.max_channel.c_str(), d.max_test_value, d.max_reference_value);
  c.metrics.push_back({"max abs error", b});
  c.metrics.push_back(
      {"warn pixels", num(uint64_t(d.warn_pixels)) + " (" + num(d.warn_percent) + "%)"});
  c.metrics.push_back(
      {"fail pixels", num(uint64_t(d.fail_pixels)) + " (" + num(d.fail_percent) + "%)"});
  c.metrics.push_back({"NaN/Inf (test)", num(uint64_t(d.nan_test + d.inf_test))});
  for (const ChannelDiff& ch : d.per_channel)
    c.metrics.push_back({"mean shift " + ch.name, num(ch.mean_shift)});
}

void add_diff_images(ReportCheck& c, const Image& test, const Image& ref, const DiffResult& d,
                     const std::string& test_label, const std::string& ref_label) {
  c.images.push_back(preview(test, test_label));
  c.images.push_back(preview(ref, ref_label));
  if (d.verdict == DiffVerdict::kMismatch) return;
  c.images.push_back({"diff x16", test.width, test.height, diff_x16_rgb(test, ref, 16.0f)});
  const std::vector<float> err = max_abs_error_map(test, ref, d.channels);
  const float scale = heatmap_scale(err, float(d.thresholds.fail));
  c.images.push_back({"error map (" + heatmap_legend(scale) + ")", test.width, test.height,
                      error_heatmap_rgb(err, test.width, test.height, scale)});
}

Verdict from_diff(DiffVerdict v) {
  switch (v) {
    case DiffVerdict::kPass:
      return Verdict::kPass;
    case DiffVerdict::kWarn:
      return Verdict::kWarn;
    default:
      return Verdict::kFail;
  }
}

// Per-scene thresholds from fixtures/ref/<stem>.json ("thresholds": {...}); defaults in docs.
DiffThresholds reference_thresholds(const fs::path& json_path, nlohmann::json* raw) {
  DiffThresholds t;
  t.fail = 0.004;
  t.fail_percent = 0.5;
  t.warn = 0.002;
  t.warn_percent = 0.1;
  if (!fs::exists(json_path)) return t;
  std::ifstream in(json_path);
  nlohmann::json j;
  in >> j;
  if (raw) *raw = j;
  const nlohmann::json th = j.value("thresholds", nlohmann::json::object());
  t.fail = th.value("fail", t.fail);
  t.fail_relative = th.value("fail_relative", t.fail_relative);
  t.fail_percent = th.value("fail_percent", t.fail_percent);
  t.warn = th.value("warn", t.warn);
  t.warn_relative = th.value("warn_relative", t.warn_relative);
  t.warn_percent = th.value("warn_percent", t.warn_percent);
  if (th.contains("hardfail")) t.hardfail = th["hardfail"].get<double>();
  return t;
}

}  // namespace

namespace {

// What every check of one run shares.
struct VerifyRun {
  const Scene& scene;
  const VerifyOptions& opt;
  const VerifyRenderer& render;
  fs::path dir;
  std::string overrides;  // " --resolution ..." as typed, or empty
  std::map<std::string, FrameOutput> frames;
  std::map<std::string, RenderSettings> settings;
  Report rep;
  void log(const std::string& s) const {
    if (!opt.quiet) std::cerr << "[verify] " << s << "\n";
  }
};

void render_backends(VerifyRun& run) {
  for (const RenderSettings& requested : run.opt.renders) {
    const std::string b = backend_name(requested.backend);
    ReportCheck c;
    c.name = "render (" + b + ")";
    c.kind = "render";
    const std::string dump_dir = (run.dir / b).string();
    c.commands.push_back("reyes render " + run.opt.scene_path + run.overrides + " --backend " + b +
                         " --dump " + dump_dir + " -o " + (run.dir / (b + ".exr")).string());
    run.log("rendering on " + b);
    RenderSettings s = requested;
    s.keep_stage_data = true;
    try {
      FrameOutput f = run.render(run.scene, s);
      write_dump(dump_dir, f.stages, s.precision == Precision::kDouble ? 8 : 4);
      write_exr((run.dir / (b + ".exr")).string(), f.image);
      c.verdict = Verdict::kPass;
      c.summary = std::to_string(f.stats.grids) + " grids, " +
                  std::to_string(f.stats.micropolygons) + " micropolygons, " +
                  num(f.stats.total_ms) + " ms";
      add_stats(c, f.stats);
      c.json = stats_to_json(f.stats);
      c.images.push_back(preview(f.image, "new (" + b + ")"));
      run.frames.emplace(b, std::move(f));
      run.settings.emplace(b, requested);
    } catch (const std::exception& e) {
      c.verdict = Verdict::kFail;
      c.summary = std::string("render failed: ") + e.what();
    }
    run.rep.checks.push_back(std::move(c));
  }
}

ReportCheck oracle_check(const VerifyRun& run, const std::string& b, const FrameOutput& f) {
  ReportCheck c;
  c.name = "oracle (" + b + ")";
  c.kind = "oracle";
  run.log("oracle on " + b);
  const OracleResult o = run_oracle(f.stages);
  c.verdict = !o.applicable ? Verdict::kSkip : (o.pass() ? Verdict::kPass : Verdict::kFail);
  c.summary = !o.applicable
                  ? o.note
                  : std::to_string(o.gated_mismatches()) +
                        " mismatches outside the edge band (gated); " +
                        std::to_string(o.samples - o.count[0]) + " samples not in agreement in all";
  for (int k = 0; k < kOracleCategoryCount; ++k) {
    const OracleCategory oc = OracleCategory(k);
    c.metrics.push_back(
        {std::string(oracle_category_name(oc)) + " (all / edge band / gated)",
         num(o.count[size_t(k)]) + " / " + num(o.edge_band[size_t(k)]) + " / " + num(o.gated(oc))});
  }
  c.metrics.push_back({"illegal winners (fill rule)", num(o.illegal_winners)});
  c.metrics.push_back({"triangles", num(o.triangles)});
  c.metrics.push_back({"oracle time (ms)", num(o.total_ms)});
  c.details = oracle_summary(o);
  c.json = oracle_to_json(o);
  if (o.applicable) {
    c.images.push_back(
        {"category map: " + oracle_legend(), o.width, o.height, oracle_category_rgb(o)});
    write_exr((run.dir / ("oracle_" + b + ".exr")).string(), oracle_category_image(o));
  }
  c.commands.push_back("reyes oracle " + (run.dir / b).string() +
                       " --png categories.png --json oracle.json");
  return c;
}

ReportCheck physical_check(const VerifyRun& run, const std::string& b, const FrameOutput& f) {
  ReportCheck p;
  p.name = "physical surface error (" + b + ")";
  p.kind = "physical";
  PhysicalOptions po;
  po.tessellation = run.opt.tessellation;
  const PhysicalResult pr = run_physical_check(run.scene, f.stages, po);
  // Holes are a verdict; the rest (the Reyes approximation's own error) is informational.
  // Motion blur and depth of field: the surface is the shutter-open one, so only measured.
  const bool gated = !frame_motion(run.scene).sampled_3d();
  p.verdict = pr.holes == 0 || !gated ? Verdict::kPass : Verdict::kFail;
  std::string where;
  for (size_t k = 0; k < pr.hole_samples.size() && k < 4; ++k)
    where += (k ? ", " : " at pixel ") + std::to_string(pr.hole_samples[k].px) + "," +
             std::to_string(pr.hole_samples[k].py);
  p.summary = num(pr.holes) + " holes (samples the surface covers well inside its coverage, " +
              "the render does not" + (gated ? "" : "; not gated with motion or a lens") + ")" +
              where + "; coverage disagreement " + num(pr.coverage_disagreement()) +
              " samples, mean relative depth error " + num(pr.depth_rel_mean);
  p.metrics = {
      {"tessellation per patch", std::to_string(pr.tessellation)},
      {"holes: uncovered / covered from behind",
       num(pr.holes_uncovered) + " / " + num(pr.holes_covered_behind)},
      {"coverage: reyes only / surface only", num(pr.raster_only) + " / " + num(pr.physical_only)},
      {"depth relative error mean / rms / max",
       num(pr.depth_rel_mean) + " / " + num(pr.depth_rel_rms) + " / " + num(pr.depth_rel_max)}};
  p.json = physical_to_json(pr);
  p.commands.push_back("reyes oracle " + (run.dir / b).string() + " --physical " +
                       run.opt.scene_path + " --tessellation " +
                       std::to_string(run.opt.tessellation));
  return p;
}

ReportCheck dump_diff_check(const VerifyRun& run) {
  ReportCheck c;
  c.name = "dump-diff (cpu vs gpu)";
  c.kind = "dump_diff";
  DumpDiffOptions o;
  o.scene = &run.scene;  // the error model's operands, when the builds' arithmetic differs
  o.image_a = &run.frames.at("cpu").image;
  o.image_b = &run.frames.at("gpu").image;
  const DumpDiffResult d = diff_dumps(run.frames.at("cpu").stages, run.frames.at("gpu").stages, o);
  c.verdict = d.status == DumpDiffStatus::kEqual       ? Verdict::kPass
              : d.status == DumpDiffStatus::kExplained ? Verdict::kWarn
                                                       : Verdict::kFail;
  c.summary = std::string("stages: leaves ") + dump_diff_status_name(d.leaves.status) + ", grids " +
              dump_diff_status_name(d.grids.status) + ", samples " +
              dump_diff_status_name(d.samples.status);
  c.details = dump_diff_summary(d, "cpu", "gpu");
  c.json = dump_diff_to_json(d);
  c.commands.push_back("reyes dump-diff " + (run.dir / "cpu").string() + " " +
                       (run.dir / "gpu").string() + " --scene " + run.opt.scene_path +
                       " --map samples_diff.exr");
  return c;
}

// The error model against the double reference (docs/verification.md section 7): every bound of
// a float backend's dump must contain its measured error against the double render's. A ratio
// above 1 is a bug in the bound (fail).
ReportCheck containment_check(const VerifyRun& run, const std::string& backend,
                              const FrameOutput& dbl, const fs::path& double_dir) {
  ReportCheck c;
  c.name = "error model vs double (" + backend + ")";
  c.kind = "containment";
  DumpDiffOptions o;
  o.scene = &run.scene;
  o.model = DiffModel::kBound;
  o.image_a = &run.frames.at(backend).image;
  o.image_b = &dbl.image;
  const DumpDiffResult d = diff_dumps(run.frames.at(backend).stages, dbl.stages, o);
  const ModelDiff& m = d.model;
  const bool contained = m.P.beyond + m.P_later.beyond + m.raster.beyond + m.N.beyond +
                             m.Ci.beyond + m.depth.beyond + m.sample_color.beyond +
                             m.pixel.beyond ==
                         0;
  // Ill-conditioned vertices and split decisions that flip between float and double are facts
  // of the scene, reported; lost geometry (an unexplained leaf region) is a failure.
  c.verdict = contained && m.unexplained == 0 && d.leaves.status != DumpDiffStatus::kFail
                  ? Verdict::kPass
                  : Verdict::kFail;
  c.summary = std::string(contained ? "every bound contains its measured error"
                                    : "a bound does not contain its measured error") +
              "; largest ratio P " + num(m.P.max_ratio) + ", N " + num(m.N.max_ratio) + ", Ci " +
              num(m.Ci.max_ratio) + ", depth " + num(m.depth.max_ratio) + "; " +
              std::to_string(m.ill_conditioned_vertices) + " ill-conditioned vertices";
  c.details = dump_diff_summary(d, backend, "double");
  c.json = dump_diff_to_json(d);
  c.commands.push_back("reyes dump-diff " + (run.dir / backend).string() + " " +
                       double_dir.string() + " --scene " + run.opt.scene_path +
                       " --json model.json");
  return c;
}

// The settings a render was made with, as a reference's JSON records them: whatever changes
// the image (the scene's options after the overrides, and the render switches).
nlohmann::json effective_settings(const Scene& scene, const RenderSettings& s) {
  const RenderOptions& o = scene.options;
  return {{"resolution", {o.xres, o.yres}},
          {"pixel_samples", {o.pixel_samples_x, o.pixel_samples_y}},
          {"shading_rate", o.shading_rate},
          {"precision", precision_name(s.precision)},
          {"raster", rasterizer_name(s.rasterizer)},
          {"sampler", time_lens_name(s.time_lens)},
          {"seed", s.seed},
          {"dicing", o.crack_free_dicing ? "watertight" : "per-leaf"},
          {"displacement", o.displacement ? "on" : "off"}};
}

// Writes the reference of these settings (the CPU render) and its JSON, keeping the thresholds
// of an existing JSON.
void write_reference(const VerifyRun& run, const FrameOutput& f, const fs::path& ref_exr,
                     const fs::path& ref_json) {
  nlohmann::json j = nlohmann::json::object();
  if (fs::exists(ref_json)) {
    std::ifstream in(ref_json);
    in >> j;
  }
  if (!j.contains("thresholds")) {
    const DiffThresholds t = reference_thresholds(fs::path(), nullptr);
    j["thresholds"] = {{"fail", t.fail},
                       {"fail_percent", t.fail_percent},
                       {"warn", t.warn},
                       {"warn_percent", t.warn_percent}};
  }
  j["image"] = ref_exr.filename().string();
  j["scene"] = fs::path(run.opt.scene_path).filename().string();
  j["render"] = effective_settings(run.scene, run.settings.at("cpu"));
  j["regenerate"] = run.opt.regenerate_command;
  fs::create_directories(ref_exr.parent_path());
  write_exr(ref_exr.string(), f.image);
  std::ofstream out(ref_json);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(ref_json.string() + ": cannot write");
}

ReportCheck image_check(const VerifyRun& run, const std::string& b, const FrameOutput& f,
                        const fs::path& ref_exr, const fs::path& ref_json) {
  ReportCheck c;
  c.name = "image vs reference (" + b + ")";
  c.kind = "image";
  c.commands.push_back("reyes diff " + (run.dir / (b + ".exr")).string() + " " + ref_exr.string());
  // Remaking it writes this file only: references at other settings have other names.
  c.commands.push_back("regenerate the reference: " + run.opt.regenerate_command);
  if (!fs::exists(ref_exr)) {
    c.verdict = Verdict::kSkip;
    c.summary = "no reference image " + ref_exr.string() +
                " for these settings (make one: " + run.opt.regenerate_command + ")";
    return c;
  }
  try {
    nlohmann::json raw;
    const DiffThresholds t = reference_thresholds(ref_json, &raw);
    const nlohmann::json now = effective_settings(run.scene, run.settings.at(b));
    if (!raw.contains("render") || raw["render"] != now) {
      c.verdict = Verdict::kFail;
      c.summary = "reference " + ref_exr.string() + " was made with other settings (" +
                  (raw.contains("render") ? raw["render"].dump() : std::string("none recorded")) +
                  ") than this render (" + now.dump() + ")";
      return c;
    }
    const Image ref = read_exr(ref_exr.string());
    const DiffResult d = compare(f.image, ref, t);
    c.verdict = from_diff(d.verdict);
    c.summary = std::string("reyes diff verdict ") + verdict_name(d.verdict) +
                (d.reasons.empty() ? "" : ": " + d.reasons[0]);
    add_diff_metrics(c, d);
    add_diff_images(c, f.image, ref, d, "new (" + b + ")", "reference");
    c.details = format_summary(d, b, "reference");
    nlohmann::json j;
    to_json(j, d);
    c.json = j;
  } catch (const std::exception& e) {
    c.verdict = Verdict::kFail;
    c.summary = std::string("cannot compare: ") + e.what();
  }
  return c;
}

// The scene's own expectations (<stem>.expect.json), on the image of backend `b`.
ReportCheck expectations_check(const std::string& b, const FrameOutput& f, const fs::path& path) {
  ReportCheck c;
  c.name = "expectations (" + b + ")";
  c.kind = "expectations";
  if (!fs::exists(path)) {
    c.verdict = Verdict::kSkip;
    c.summary = "no expectations file " + path.string();
    return c;
  }
  try {
    std::ifstream in(path);
    nlohmann::json spec;
    in >> spec;
    const std::vector<ExpectationResult> results = check_expectations(spec, f.image, path.string());
    size_t failed = 0, not_applicable = 0;
    for (const ExpectationResult& r : results) {
      failed += !r.passed;
      not_applicable += !r.applicable;
      c.metrics.push_back({r.name, std::string(r.passed ? "pass: " : "FAIL: ") + r.detail});
      if (!r.passed)
        c.details += r.name + ": " + r.detail + (r.why.empty() ? "" : " (" + r.why + ")") + "\n";
    }
    c.verdict = failed ? Verdict::kFail : Verdict::kPass;
    c.summary = std::to_string(results.size() - failed - not_applicable) + " of " +
                std::to_string(results.size()) + " expectations of " + path.filename().string() +
                " hold" +
                (not_applicable
                     ? " (" + std::to_string(not_applicable) + " not applicable at this resolution)"
                     : "");
    c.json = {{"file", path.string()}, {"expectations", expectations_to_json(results)}};
  } catch (const std::exception& e) {
    c.verdict = Verdict::kFail;
    c.summary = std::string("cannot check expectations: ") + e.what();
  }
  return c;
}

std::vector<ReportCheck> drift_checks(const VerifyRun& run) {
  std::vector<ReportCheck> out;
  ReportCheck c;
  c.name = "float vs double drift (cpu)";
  c.kind = "drift";
  run.log("rendering the double-precision reference");
  RenderSettings s = run.settings.at("cpu");
  s.precision = Precision::kDouble;
  s.keep_stage_data = true;  // the error model's containment check reads its stages
  const FrameOutput& single = run.frames.at("cpu");
  try {
    const FrameOutput dbl = run.render(run.scene, s);
    DiffThresholds t;  // reported with reyes diff's defaults; the verdict uses the mean
    const DiffResult d = compare(single.image, dbl.image, t);
    c.verdict = d.mean_abs_error <= kDriftWarnMeanAbs   ? Verdict::kPass
                : d.mean_abs_error <= kDriftFailMeanAbs ? Verdict::kWarn
                                                        : Verdict::kFail;
    if (d.verdict == DiffVerdict::kMismatch) c.verdict = Verdict::kFail;
    c.summary = "mean abs error float vs double " + num(d.mean_abs_error) + " (warn > " +
                num(kDriftWarnMeanAbs) + ", fail > " + num(kDriftFailMeanAbs) + ")";
    add_diff_metrics(c, d);
    add_diff_images(c, single.image, dbl.image, d, "float", "double");
    nlohmann::json j;
    to_json(j, d);
    c.json = j;
    c.commands.push_back("reyes render " + run.opt.scene_path + run.overrides +
                         " --precision double -o double.exr && reyes diff " +
                         (run.dir / "cpu.exr").string() + " double.exr");
    const fs::path double_dir = run.dir / "double";
    write_dump(double_dir.string(), dbl.stages, 8);
    out.push_back(c);
    for (const auto& [b, f] : run.frames)
      if (!f.stages.samples.empty() && f.stages.info.precision == "float")
        out.push_back(containment_check(run, b, dbl, double_dir));
    return out;
  } catch (const std::exception& e) {
    c.verdict = Verdict::kFail;
    c.summary = std::string("double render failed: ") + e.what();
  }
  out.push_back(c);
  return out;
}

}  // namespace

std::string reference_image_path(const std::string& ref_dir, const std::string& scene_path,
                                 const std::string& tag) {
  const std::string stem = fs::path(scene_path).stem().string();
  return (fs::path(ref_dir) / (stem + (tag.empty() ? "" : "@" + tag) + ".exr")).string();
}

Report run_verify(const Scene& scene, const VerifyOptions& opt, const VerifyRenderer& render) {
  VerifyRun run{scene,
                opt,
                render,
                fs::path(opt.report_dir),
                opt.overrides.empty() ? "" : " " + opt.overrides,
                {},
                {},
                {}};
  const fs::path scene_path(opt.scene_path);
  const std::string stem = scene_path.stem().string();
  fs::create_directories(run.dir);
  run.rep.title = "reyes verify " + stem;
  run.rep.scene = opt.scene_path;
  const std::string backend_arg = opt.renders.size() > 1
                                      ? std::string("both")
                                      : std::string(backend_name(opt.renders.at(0).backend));
  run.rep.command = "reyes verify " + opt.scene_path + " --backend " + backend_arg + " --report " +
                    opt.report_dir + run.overrides;

  render_backends(run);
  std::vector<std::pair<std::string, const RenderStats*>> rendered;
  for (const auto& [b, f] : run.frames) rendered.emplace_back(b, &f.stats);
  run.rep.checks.push_back(warnings_check(scene, rendered));
  for (const auto& [b, f] : run.frames) {
    run.rep.checks.push_back(oracle_check(run, b, f));
    // The physical check traces the scene's patches at rest, with pinhole rays.
    const bool moving = f.stages.info.motion.count > 1 || f.stages.info.camera.has_lens();
    if (opt.physical && !moving) run.rep.checks.push_back(physical_check(run, b, f));
  }
  const fs::path expect_path = opt.expect_path.empty()
                                   ? scene_path.parent_path() / (stem + ".expect.json")
                                   : fs::path(opt.expect_path);
  for (const auto& [b, f] : run.frames)
    run.rep.checks.push_back(expectations_check(b, f, expect_path));
  if (run.frames.count("cpu") && run.frames.count("gpu"))
    run.rep.checks.push_back(dump_diff_check(run));
  const fs::path ref_dir =
      opt.ref_dir.empty() ? scene_path.parent_path() / "ref" : fs::path(opt.ref_dir);
  const fs::path ref_exr =
      reference_image_path(ref_dir.string(), opt.scene_path, opt.reference_tag);
  const fs::path ref_json = fs::path(ref_exr).replace_extension(".json");
  if (opt.write_reference && run.frames.count("cpu")) {
    run.log("writing the reference " + ref_exr.string());
    write_reference(run, run.frames.at("cpu"), ref_exr, ref_json);
  }
  for (const auto& [b, f] : run.frames)
    run.rep.checks.push_back(image_check(run, b, f, ref_exr, ref_json));
  if (opt.drift && run.frames.count("cpu") && run.settings.at("cpu").precision == Precision::kFloat)
    for (ReportCheck& c : drift_checks(run)) run.rep.checks.push_back(std::move(c));
  write_report(run.dir.string(), run.rep);
  return run.rep;
}

}  // namespace reyes
