// `reyes oracle DUMPDIR`: the Embree coverage oracle over a dump (docs/verification.md).
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "output_paths.h"
#include "render_cli.h"
#include "reyes/compare/commands.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/compare/oracle.h"
#include "reyes/io/dump.h"
#include "reyes/io/image_io.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {

namespace {

struct OracleArgs {
  std::string dump, json, map, png, physical;
  int tessellation = 64;
  OracleOptions options;
  bool quiet = false;
};

int run_oracle_command(const OracleArgs& a) {
  if (int rc = prepare_outputs("oracle", {{a.json, "--json", OutputKind::kJson},
                                          {a.map, "--map", OutputKind::kExr},
                                          {a.png, "--png", OutputKind::kPng}}))
    return rc;
  StageData data;
  if (int rc = read_dump_or_report(a.dump, "oracle", data)) return rc;
  OracleOptions opt = a.options;
  opt.keep_sample_categories = !a.map.empty() || !a.png.empty();
  OracleResult r;
  PhysicalResult phys;
  bool have_phys = false;
  try {
    r = run_oracle(data, opt);
    if (!a.physical.empty()) {
      RenderCliOptions ro;
      ro.quiet = true;
      Scene scene;
      if (int rc = load_scene_or_report(a.physical, ro, "oracle", scene)) return rc;
      PhysicalOptions po;
      po.tessellation = a.tessellation;
      phys = run_physical_check(scene, data, po);
      have_phys = true;
    }
  } catch (const std::exception& e) {
    return report_error("oracle", e);
  }
  if (!a.quiet) std::cout << oracle_summary(r);
  if (have_phys && !a.quiet) {
    std::printf(
        "physical (tessellation %d, %llu triangles): coverage disagreement %llu of %llu "
        "samples (reyes only %llu, surface only %llu); depth relative error mean %.3g, "
        "max %.3g; holes %llu (uncovered %llu, covered from behind %llu)\n",
        phys.tessellation, (unsigned long long)phys.triangles,
        (unsigned long long)phys.coverage_disagreement(), (unsigned long long)phys.samples,
        (unsigned long long)phys.raster_only, (unsigned long long)phys.physical_only,
        phys.depth_rel_mean, phys.depth_rel_max, (unsigned long long)phys.holes,
        (unsigned long long)phys.holes_uncovered, (unsigned long long)phys.holes_covered_behind);
    for (size_t k = 0; k < phys.hole_samples.size() && k < 8; ++k)
      std::printf("  hole at pixel %d,%d sample %d, on primitive %u\n", phys.hole_samples[k].px,
                  phys.hole_samples[k].py, phys.hole_samples[k].sample, phys.hole_samples[k].prim);
  }
  try {
    if (!a.json.empty()) {
      nlohmann::json j = oracle_to_json(r);
      j["dump"] = a.dump;
      j["options"] = {{"depth_tolerance", opt.depth_tolerance},
                      {"edge_band_units", opt.edge_band_units}};
      if (have_phys) j["physical"] = physical_to_json(phys);
      std::ofstream out(a.json);
      out << j.dump(2) << "\n";
      if (!out) throw std::runtime_error(a.json + ": cannot write");
    }
    if (!a.map.empty()) write_exr(a.map, oracle_category_image(r));
    if (!a.png.empty()) write_png_rgb(a.png, r.width, r.height, oracle_category_rgb(r));
  } catch (const std::exception& e) {
    std::cerr << "reyes oracle: " << e.what() << "\n";
    return kExitCannotWrite;
  }
  if (!r.applicable) return kExitWarn;
  return r.pass() ? kExitOk : kExitFail;
}

}  // namespace

Command add_oracle_command(CLI::App& parent) {
  auto a = std::make_shared<OracleArgs>();
  CLI::App* app = parent.add_subcommand(
      "oracle",
      "Embree coverage oracle: ray-cast every sample against the dump's micropolygons in raster\n"
      "space and classify it (agree / hole / over-coverage / wrong winner / depth mismatch).\n"
      "Exit status: 0 no gated mismatch, 1 not applicable, 2 gated mismatches (or an error\n"
      "code of the table in 'reyes --help').");
  app->add_option("dump", a->dump, "Dump directory (reyes render --dump DIR)")->required();
  app->add_option("--json", a->json, "Write the counts and examples as JSON");
  app->add_option("--map", a->map, "Write a per-pixel category EXR (category, gated, mismatches)");
  app->add_option("--png", a->png, "Write the category map as a PNG (legend in docs)");
  app->add_option("--physical", a->physical,
                  "Also ray-cast the scene's original patches (this RIB) finely tessellated: "
                  "the geometric error of the Reyes approximation");
  app->add_option("--tessellation", a->tessellation, "Quads per patch side for --physical")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  app->add_option("--depth-tolerance", a->options.depth_tolerance,
                  "Relative depth tolerance between the rasterizer and Embree")
      ->capture_default_str();
  app->add_option("--edge-band", a->options.edge_band_units,
                  "Edge band half-width in fixed-point units (1/256 px)")
      ->capture_default_str();
  app->add_flag("--quiet,-q", a->quiet, "No summary on stdout");
  return {app, [a] { return run_oracle_command(*a); }};
}

}  // namespace reyes
