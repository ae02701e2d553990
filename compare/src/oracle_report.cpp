// The oracle's results as JSON and as the summary table `reyes oracle` prints.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "reyes/compare/oracle.h"

namespace reyes {

nlohmann::json oracle_to_json(const OracleResult& r) {
  nlohmann::json j;
  j["check"] = "oracle";
  j["applicable"] = r.applicable;
  if (!r.note.empty()) j["note"] = r.note;
  j["verdict"] = !r.applicable ? "skip" : (r.pass() ? "pass" : "fail");
  j["width"] = r.width;
  j["height"] = r.height;
  j["spp"] = r.spp;
  j["samples"] = r.samples;
  j["micropolygons"] = r.micropolygons;
  j["triangles"] = r.triangles;
  j["skipped_guard_band_micropolygons"] = r.skipped_guard_band;
  j["culled_backfacing_triangles"] = r.culled_backfacing;
  j["degenerate_triangles"] = r.degenerate;
  j["motion_keys"] = r.motion_keys;
  nlohmann::json cats = nlohmann::json::object();
  for (int c = 0; c < kOracleCategoryCount; ++c) {
    const OracleCategory oc = OracleCategory(c);
    cats[oracle_category_name(oc)] = {{"count", r.count[size_t(c)]},
                                      {"edge_band", r.edge_band[size_t(c)]},
                                      {"edge_band_rule_violations", r.rule_violations[size_t(c)]},
                                      {"gated", r.gated(oc)}};
  }
  j["categories"] = cats;
  j["illegal_winners"] = r.illegal_winners;
  j["depth_ties"] = {{"explained_by_overlap", r.ties_overlap},
                     {"unexplained", r.ties_unexplained},
                     {"in_edge_band", r.edge_band[size_t(OracleCategory::kDepthTie)]}};
  j["gated_mismatches"] = r.gated_mismatches();
  j["max_relative_depth_error_agree"] = r.max_depth_error_agree;
  j["time_ms"] = {{"build", r.build_ms}, {"trace", r.trace_ms}, {"total", r.total_ms}};
  nlohmann::json ex = nlohmann::json::array();
  for (const OracleExample& e : r.examples) {
    nlohmann::json x = {{"sample", e.sample},
                        {"pixel", {e.px, e.py}},
                        {"s", e.s},
                        {"category", oracle_category_name(e.category)},
                        {"edge_band", e.edge_band},
                        {"rule_violation", e.rule_violation},
                        {"raster_depth", e.raster_depth},
                        {"embree_depth", e.embree_depth}};
    if (e.edge_distance_units < 1e299) x["edge_distance_units"] = e.edge_distance_units;
    if (e.raster_grid != ~0u) x["raster"] = {{"grid", e.raster_grid}, {"mp", e.raster_mp}};
    if (e.embree_grid != ~0u)
      x["embree"] = {{"grid", e.embree_grid}, {"mp", e.embree_mp}, {"tri", e.embree_tri}};
    ex.push_back(x);
  }
  j["examples"] = ex;
  j["legend"] = oracle_legend();
  return j;
}

std::string oracle_summary(const OracleResult& r) {
  std::string out;
  char line[256];
  if (!r.applicable) return "oracle: not applicable: " + r.note + "\n";
  std::snprintf(line, sizeof line,
                "oracle: %dx%d, %d spp, %llu samples, %llu triangles (%llu mp)\n", r.width,
                r.height, r.spp, (unsigned long long)r.samples, (unsigned long long)r.triangles,
                (unsigned long long)r.micropolygons);
  out += line;
  std::snprintf(line, sizeof line,
                "  skipped: %llu mp outside the guard band, %llu back-facing and %llu zero-area "
                "triangles\n",
                (unsigned long long)r.skipped_guard_band, (unsigned long long)r.culled_backfacing,
                (unsigned long long)r.degenerate);
  out += line;
  std::snprintf(line, sizeof line, "  %-16s %12s %12s %14s %10s\n", "category", "samples",
                "edge band", "rule violations", "gated");
  out += line;
  for (int c = 0; c < kOracleCategoryCount; ++c) {
    const OracleCategory oc = OracleCategory(c);
    std::snprintf(
        line, sizeof line, "  %-16s %12llu %12llu %14llu %10llu\n", oracle_category_name(oc),
        (unsigned long long)r.count[size_t(c)], (unsigned long long)r.edge_band[size_t(c)],
        (unsigned long long)r.rule_violations[size_t(c)], (unsigned long long)r.gated(oc));
    out += line;
  }
  std::snprintf(line, sizeof line,
                "  illegal winners (fill rule, key): %llu; max relative depth error (agree): "
                "%.3g\n",
                (unsigned long long)r.illegal_winners, r.max_depth_error_agree);
  out += line;
  std::snprintf(line, sizeof line,
                "  depth ties: %llu in the edge band, %llu where both surfaces own the sample, "
                "%llu unexplained (gated)\n",
                (unsigned long long)r.edge_band[size_t(OracleCategory::kDepthTie)],
                (unsigned long long)r.ties_overlap, (unsigned long long)r.ties_unexplained);
  out += line;
  std::snprintf(line, sizeof line, "  time: build %.0f ms, trace %.0f ms, total %.0f ms\n",
                r.build_ms, r.trace_ms, r.total_ms);
  out += line;
  out += std::string("  verdict: ") + (r.pass() ? "PASS" : "FAIL") + " (" +
         std::to_string(r.gated_mismatches()) + " gated mismatches)\n";
  return out;
}

nlohmann::json physical_to_json(const PhysicalResult& r) {
  nlohmann::json holes = nlohmann::json::array();
  for (const PhysicalHole& h : r.hole_samples) holes.push_back({h.px, h.py, h.sample, h.prim});
  return {{"check", "physical"},
          {"tessellation", r.tessellation},
          {"samples", r.samples},
          {"triangles", r.triangles},
          {"skipped_triangles", r.skipped_triangles},
          {"raster_covered", r.raster_covered},
          {"physical_covered", r.physical_covered},
          {"raster_only", r.raster_only},
          {"physical_only", r.physical_only},
          {"coverage_disagreement", r.coverage_disagreement()},
          {"coverage_disagreement_fraction",
           r.samples ? double(r.coverage_disagreement()) / double(r.samples) : 0.0},
          {"both_covered", r.both},
          {"depth_relative_error",
           {{"mean", r.depth_rel_mean}, {"rms", r.depth_rel_rms}, {"max", r.depth_rel_max}}},
          {"holes",
           {{"count", r.holes},
            {"uncovered", r.holes_uncovered},
            {"covered_behind", r.holes_covered_behind},
            {"candidates", r.hole_candidates},
            {"first", holes}}},
          {"time_ms", {{"build", r.build_ms}, {"trace", r.trace_ms}}}};
}

}  // namespace reyes
