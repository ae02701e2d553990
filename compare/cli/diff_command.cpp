// `reyes diff TEST REFERENCE`: idiff-style image regression (or, with --welch, the per-pixel
// statistical comparison of two moment renders). Exit status: the verdict (0 pass, 1 warn,
// 2 fail, 3 not comparable) or a file error of the table in exit_codes.h.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "output_paths.h"
#include "reyes/compare/commands.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/compare/heatmap.h"
#include "reyes/compare/image_metrics.h"
#include "reyes/compare/welch_test.h"
#include "reyes/io/image_io.h"

namespace reyes {

namespace {

struct DiffOptions {
  std::string test_path, reference_path;
  std::string out_path, heatmap_path, json_path;
  DiffThresholds thresholds;
  float heatmap_max = 0.0f;  // 0: automatic
  bool quiet = false;
  bool welch = false;
  double alpha = 0.01;
};

// A non-negative number, +inf allowed ("inf").
CLI::Validator non_negative_or_inf() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        char* end = nullptr;
        double v = std::strtod(s.c_str(), &end);
        if (end == s.c_str() || *end != '\0' || std::isnan(v) || v < 0)
          return "'" + s + "' is not a non-negative number (inf allowed)";
        return {};
      },
      "NONNEGATIVE");
}

bool write_json(const std::string& path, const nlohmann::json& j, std::string* error) {
  if (path == "-") {
    std::cout << j.dump(2) << "\n";
    return true;
  }
  std::string temp = path + ".tmp";
  {
    std::ofstream f(temp, std::ios::binary | std::ios::trunc);
    if (!f) {
      *error = "cannot write '" + path + "': cannot create '" + temp + "'";
      return false;
    }
    f << j.dump(2) << "\n";
    f.flush();
    if (!f) {
      *error = "cannot write '" + path + "': write failed";
      std::remove(temp.c_str());
      return false;
    }
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    *error = "cannot write '" + path + "': rename failed";
    std::remove(temp.c_str());
    return false;
  }
  return true;
}

// Reads an input EXR; on failure prints why and returns 66 (missing) or 65 (not a readable
// EXR), else 0.
int read_input(const std::string& path, const char* what, Image& image) {
  try {
    image = read_exr(path);
    return kExitOk;
  } catch (const ImageError& e) {
    std::cerr << "reyes diff: " << what << ": " << e.what() << "\n";
    std::error_code ec;
    return std::filesystem::is_regular_file(path, ec) ? kExitBadInput : kExitNoInput;
  }
}

int run_welch(const DiffOptions& o, const Image& a, const Image& b) {
  WelchOptions wo;
  wo.alpha = o.alpha;
  WelchResult r = welch_compare(a, b, wo);
  if (r.verdict == DiffVerdict::kMismatch)
    std::cerr << "reyes diff: " << o.test_path << " vs " << o.reference_path << ": " << r.mismatch
              << "\n";
  if (!o.quiet && !(o.json_path == "-"))
    std::cout << format_welch_summary(r, o.test_path, o.reference_path);
  if (!o.json_path.empty()) {
    nlohmann::json j = r;
    j["test_image"] = o.test_path;
    j["reference_image"] = o.reference_path;
    std::string err;
    if (!write_json(o.json_path, j, &err)) {
      std::cerr << "reyes diff: " << err << "\n";
      return kExitCannotWrite;
    }
  }
  return r.exit_status();
}

int run_diff(const DiffOptions& o) {
  if (int rc = prepare_outputs("diff", {{o.out_path, "--out", OutputKind::kExr},
                                        {o.heatmap_path, "--heatmap", OutputKind::kPng},
                                        {o.json_path, "--json", OutputKind::kJson}}))
    return rc;
  Image test, reference;
  if (int rc = read_input(o.test_path, "test image", test)) return rc;
  if (int rc = read_input(o.reference_path, "reference image", reference)) return rc;
  if (o.welch) return run_welch(o, test, reference);

  DiffResult r = compare(test, reference, o.thresholds);
  const bool summary_to_stdout = !o.quiet && o.json_path != "-";
  nlohmann::json j = r;
  j["test_image"] = o.test_path;
  j["reference_image"] = o.reference_path;

  // Writes the JSON (when asked) and returns `status`, or the file-error status if it can't.
  auto finish = [&](int status) -> int {
    std::string err;
    if (!o.json_path.empty() && !write_json(o.json_path, j, &err)) {
      std::cerr << "reyes diff: " << err << "\n";
      return kExitCannotWrite;
    }
    return status;
  };
  if (r.verdict == DiffVerdict::kMismatch) {
    std::cerr << "reyes diff: " << o.test_path << " vs " << o.reference_path << ": " << r.mismatch
              << "\n";
    if (summary_to_stdout) std::cout << format_summary(r, o.test_path, o.reference_path);
    return finish(r.exit_status());
  }

  std::string legend;
  try {
    if (!o.out_path.empty()) {
      write_exr(o.out_path, abs_difference_image(test, reference, r.channels),
                ExrPixelType::kFloat);
      j["diff_image"] = o.out_path;
    }
    if (!o.heatmap_path.empty()) {
      std::vector<float> err = max_abs_error_map(test, reference, r.channels);
      float scale =
          o.heatmap_max > 0 ? o.heatmap_max : heatmap_scale(err, float(o.thresholds.fail));
      write_png_rgb(o.heatmap_path, test.width, test.height,
                    error_heatmap_rgb(err, test.width, test.height, scale));
      legend = heatmap_legend(scale);
      j["heatmap"] = {{"path", o.heatmap_path}, {"ramp", "inferno"}, {"max", scale}};
    }
  } catch (const std::exception& e) {
    std::cerr << "reyes diff: " << e.what() << "\n";
    return kExitCannotWrite;
  }

  if (summary_to_stdout) {
    std::cout << format_summary(r, o.test_path, o.reference_path);
    if (!o.out_path.empty()) std::cout << "  wrote |test-ref| to " << o.out_path << "\n";
    if (!legend.empty()) std::cout << "  wrote " << o.heatmap_path << ": " << legend << "\n";
  }
  return finish(r.exit_status());
}

}  // namespace

Command add_diff_command(CLI::App& parent) {
  auto o = std::make_shared<DiffOptions>();
  CLI::App* app = parent.add_subcommand(
      "diff",
      "Compare a test image with a reference EXR, idiff-style: a pixel warns (fails) when some "
      "channel's |test-ref| exceeds --warn (--fail) and its relative error exceeds "
      "--warnrelative (--failrelative). Exit status: 0 pass, 1 warn, 2 fail, 3 not comparable "
      "(size or channels differ). With --welch: per-pixel Welch t-test of two --moments renders.");
  app->add_option("test", o->test_path, "The new image (EXR)")->required();
  app->add_option("reference", o->reference_path, "The reference image (EXR)")->required();
  app->add_option("--out", o->out_path, "Write |test-ref| per compared channel to this EXR");
  app->add_option("--heatmap", o->heatmap_path,
                  "Write the per-pixel max |test-ref| as a PNG through the inferno colour ramp");
  app->add_option("--heatmap-max", o->heatmap_max,
                  "Error mapped to the top of the heatmap ramp (default: max(max error, --fail))")
      ->check(CLI::PositiveNumber);
  app->add_option("--json", o->json_path, "Write the metrics as JSON to this file ('-': stdout)");
  DiffThresholds& t = o->thresholds;
  auto nn = non_negative_or_inf();
  app->add_option("--fail", t.fail, "Absolute error above which a pixel fails")
      ->capture_default_str()
      ->check(nn);
  app->add_option("--failrelative", t.fail_relative,
                  "Relative error |t-r|/max(|r|,1e-6) a failing pixel must also exceed")
      ->capture_default_str()
      ->check(nn);
  app->add_option("--failpercent", t.fail_percent,
                  "Percent of pixels allowed to fail before the image fails")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app->add_option("--warn", t.warn, "Absolute error above which a pixel warns")
      ->capture_default_str()
      ->check(nn);
  app->add_option("--warnrelative", t.warn_relative,
                  "Relative error a warning pixel must also exceed")
      ->capture_default_str()
      ->check(nn);
  app->add_option("--warnpercent", t.warn_percent,
                  "Percent of pixels allowed to warn before the image warns")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app->add_option("--hardfail", t.hardfail,
                  "Fail if any channel's |test-ref| exceeds this, whatever the percentages")
      ->capture_default_str()
      ->check(nn);
  app->add_option("--channels", t.channels,
                  "Channels to compare, comma-separated (default: R,G,B,A where present; all "
                  "must be in both images)")
      ->delimiter(',');
  app->add_flag("--z", t.include_z, "Also compare Z (with the default channel list)");
  app->add_flag("-q,--quiet", o->quiet, "Print no summary (errors still go to stderr)");
  app->add_flag("--welch", o->welch,
                "Per-pixel Welch t-test on the moment channels (R.sum, R.sumsq, ..., count) "
                "instead of the threshold comparison: exit 0 pass, 2 fail, 3 no moments");
  app->add_option("--alpha", o->alpha, "Family-wise significance level of --welch (Sidak)")
      ->capture_default_str()
      ->check(CLI::Range(1e-12, 0.5));

  Command cmd;
  cmd.app = app;
  cmd.run = [o]() { return run_diff(*o); };
  return cmd;
}

}  // namespace reyes
