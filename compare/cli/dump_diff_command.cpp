// `reyes dump-diff A B`: compares two dump directories stage by stage (docs/verification.md).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "output_paths.h"
#include "render_cli.h"
#include "reyes/compare/commands.h"
#include "reyes/compare/dump_diff.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/io/dump.h"
#include "reyes/io/image_io.h"
#include "reyes/scene/scene.h"

namespace reyes {

namespace {

struct DumpDiffArgs {
  std::string a, b, json, map, scene, model = "auto";
  std::vector<std::string> images;  // the two renders' EXRs (optional)
  DumpDiffOptions options;
  bool quiet = false;
};

int run_dump_diff(const DumpDiffArgs& args) {
  if (int rc = prepare_outputs("dump-diff", {{args.json, "--json", OutputKind::kJson},
                                             {args.map, "--map", OutputKind::kExr}}))
    return rc;
  StageData a, b;
  if (int rc = read_dump_or_report(args.a, "dump-diff", a)) return rc;
  if (int rc = read_dump_or_report(args.b, "dump-diff", b)) return rc;
  DumpDiffOptions options = args.options;
  options.model = args.model == "ulps"    ? DiffModel::kUlps
                  : args.model == "bound" ? DiffModel::kBound
                                          : DiffModel::kAuto;
  Scene scene;
  if (resolve_diff_model(options, a.info, b.info) == DiffModel::kBound) {
    // The error model's operands come from the scene: the one named, else the dump's own.
    const std::string path = args.scene.empty() ? a.info.scene : args.scene;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      std::cerr << "reyes dump-diff: " << a.info.arithmetic << " " << a.info.precision << " vs "
                << b.info.arithmetic << " " << b.info.precision
                << " arithmetic is compared under the error model, which needs the scene: '" << path
                << "' (from " << (args.scene.empty() ? "info.json" : "--scene")
                << ") is not a file; pass --scene FILE.rib (or --model ulps)\n";
      return kExitNoInput;
    }
    RenderCliOptions ro;
    ro.quiet = true;
    if (int rc = load_scene_or_report(path, ro, "dump-diff", scene)) return rc;
    options.scene = &scene;
  }
  Image image_a, image_b;
  if (args.images.size() == 2) {
    try {
      image_a = read_exr(args.images[0]);
      image_b = read_exr(args.images[1]);
    } catch (const std::exception& e) {
      return report_error("dump-diff", e);
    }
    options.image_a = &image_a;
    options.image_b = &image_b;
  }
  DumpDiffResult r;
  try {
    r = diff_dumps(a, b, options);
  } catch (const std::exception& e) {
    return report_error("dump-diff", e);
  }
  if (!args.quiet) std::cout << dump_diff_summary(r, args.a, args.b);
  try {
    if (!args.json.empty()) {
      nlohmann::json j = dump_diff_to_json(r);
      j["a"] = args.a;
      j["b"] = args.b;
      j["options"] = {{"model", args.model},
                      {"normal_threshold", args.options.normal_threshold},
                      {"color_tolerance", args.options.color_tolerance},
                      {"max_ulps", args.options.max_ulps},
                      {"max_depth_ulps", args.options.max_depth_ulps},
                      {"threshold_relative", args.options.threshold_relative}};
      std::ofstream out(args.json);
      out << j.dump(2) << "\n";
      if (!out) throw std::runtime_error(args.json + ": cannot write");
    }
    if (!args.map.empty()) {
      if (r.incomparable)
        std::cerr << "reyes dump-diff: samples not comparable, no map\n";
      else
        write_exr(args.map, dump_diff_map(r));
    }
  } catch (const std::exception& e) {
    std::cerr << "reyes dump-diff: " << e.what() << "\n";
    return kExitCannotWrite;
  }
  return r.exit_status();
}

}  // namespace

Command add_dump_diff_command(CLI::App& parent) {
  auto a = std::make_shared<DumpDiffArgs>();
  CLI::App* app = parent.add_subcommand(
      "dump-diff",
      "Compare two dump directories stage by stage: leaves (by key, divergent subtrees by uv\n"
      "area), grids, shaded colours and samples (coverage and winners exact).\n"
      "Two strict-arithmetic dumps of one precision compare in ULPs and tolerances; any other\n"
      "pair (FMA contraction, the GPU's production build, float against double) under the\n"
      "forward error model: a difference within both sides' bounds is accounted for, beyond\n"
      "them it fails; float against double, the float's bound must contain its measured error\n"
      "(docs/verification.md section 7). The model reads the scene (--scene, or info.json's).\n"
      "Exit status: 0 equal (or within the bounds), 1 explained differences only (divergent\n"
      "splits, ill-conditioned vertices), 2 failure (or an error code of 'reyes --help').");
  app->add_option("a", a->a, "First dump directory")->required();
  app->add_option("b", a->b, "Second dump directory")->required();
  app->add_option("--json", a->json, "Write the comparison as JSON");
  app->add_option("--map", a->map,
                  "Write an EXR of where samples differ (count, failed, category)");
  app->add_option("--model", a->model,
                  "auto: ULPs for two strict dumps of one precision, else the error model; ulps; "
                  "bound")
      ->check(CLI::IsMember({"auto", "ulps", "bound"}))
      ->capture_default_str();
  app->add_option("--scene", a->scene,
                  "The RIB both dumps were rendered from (the error model's operands; default: "
                  "the scene info.json names)");
  app->add_option("--images", a->images,
                  "A.exr B.exr: the two renders' images; under the error model their pixels are "
                  "compared with what the filter makes of the samples' differences")
      ->expected(2);
  app->add_option("--normal-threshold", a->options.normal_threshold,
                  "Error model: a normal whose angle bound exceeds this (radians) is "
                  "ill-conditioned, its N and Ci counted, not gated")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app->add_option("--color-tolerance", a->options.color_tolerance,
                  "Absolute colour tolerance (Ci and samples)")
      ->capture_default_str();
  app->add_option("--max-ulps", a->options.max_ulps, "Grid P/N tolerance in ULPs")
      ->capture_default_str();
  app->add_option("--max-depth-ulps", a->options.max_depth_ulps, "Sample depth tolerance in ULPs")
      ->capture_default_str();
  app->add_option("--threshold-relative", a->options.threshold_relative,
                  "How close to a split threshold a metric must be to explain a divergence")
      ->capture_default_str();
  app->add_flag("--quiet,-q", a->quiet, "No summary on stdout");
  return {app, [a] { return run_dump_diff(*a); }};
}

}  // namespace reyes
