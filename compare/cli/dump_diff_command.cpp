// `reyes dump-diff A B`: compares two dump directories stage by stage (docs/verification.md).
#include <CLI/CLI.hpp>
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

namespace reyes {

namespace {

struct DumpDiffArgs {
  std::string a, b, json, map;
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
  const DumpDiffResult r = diff_dumps(a, b, args.options);
  if (!args.quiet) std::cout << dump_diff_summary(r, args.a, args.b);
  try {
    if (!args.json.empty()) {
      nlohmann::json j = dump_diff_to_json(r);
      j["a"] = args.a;
      j["b"] = args.b;
      j["options"] = {{"color_tolerance", args.options.color_tolerance},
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
      "area), grids (ULPs), shaded colours and samples (coverage and winners exact).\n"
      "Exit status: 0 equal, 1 explained or in-tolerance differences only, 2 failure (or an\n"
      "error code of the table in 'reyes --help').");
  app->add_option("a", a->a, "First dump directory")->required();
  app->add_option("b", a->b, "Second dump directory")->required();
  app->add_option("--json", a->json, "Write the comparison as JSON");
  app->add_option("--map", a->map,
                  "Write an EXR of where samples differ (count, failed, category)");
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
