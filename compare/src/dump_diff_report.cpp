// dump-diff results as a summary table, JSON and a per-pixel EXR map.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "reyes/compare/dump_diff.h"

namespace reyes {

Image dump_diff_map(const DumpDiffResult& r) {
  Image img(r.width, r.height, {"count", "failed", "category"});
  if (r.map_count.empty()) return img;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const size_t p = size_t(y) * size_t(r.width) + size_t(x);
      img.at(x, y, 0) = float(r.map_count[p]);
      img.at(x, y, 1) = float(r.map_failed[p]);
      img.at(x, y, 2) = float(r.map_category[p]);
    }
  img.metadata["reyes:legend"] =
      "count: differing samples; failed: unexplained ones; category: 0 equal, 1 colour, "
      "2 depth, 3 winner, 4 coverage (worst in the pixel)";
  return img;
}

namespace {

// name: differing / compared, largest and median |A - B| / (bound A + bound B), beyond.
const std::vector<std::pair<const char*, const ModelQuantity ModelDiff::*>>& model_quantities() {
  static const std::vector<std::pair<const char*, const ModelQuantity ModelDiff::*>> q = {
      {"P", &ModelDiff::P},
      {"P_later", &ModelDiff::P_later},
      {"raster", &ModelDiff::raster},
      {"N", &ModelDiff::N},
      {"Ci", &ModelDiff::Ci},
      {"depth", &ModelDiff::depth},
      {"sample_color", &ModelDiff::sample_color},
      {"pixel", &ModelDiff::pixel}};
  return q;
}

std::string model_summary(const ModelDiff& m) {
  std::string o;
  char b[400];
  std::snprintf(
      b, sizeof b,
      "  model    %s: error/bound ratio per quantity (largest, median of the differing "
      "values); %s\n",
      m.mode.c_str(),
      m.mode == "containment" ? "a ratio above 1 is a bug in the bound" : "beyond 1 is a failure");
  o += b;
  for (const auto& [name, member] : model_quantities()) {
    const ModelQuantity& q = m.*member;
    if (q.compared == 0) continue;
    std::snprintf(
        b, sizeof b, "    %-12s %llu of %llu differ, ratio max %.3g median %.3g, %llu beyond%s%s\n",
        name, (unsigned long long)q.differ, (unsigned long long)q.compared, q.max_ratio,
        q.median_ratio, (unsigned long long)q.beyond,
        q.ill_conditioned
            ? (", " + std::to_string(q.ill_conditioned) + " ill-conditioned not gated").c_str()
            : "",
        q.max_ratio > 0 ? (" (worst: " + q.worst + ")").c_str() : "");
    o += b;
  }
  std::snprintf(b, sizeof b,
                "    ill-conditioned vertices %llu of %llu (collapsed edge %llu, conditioning "
                "%llu, grazing %llu, displaced fallback %llu)%s\n",
                (unsigned long long)m.ill_conditioned_vertices, (unsigned long long)m.vertices,
                (unsigned long long)m.ill_by_reason[0], (unsigned long long)m.ill_by_reason[1],
                (unsigned long long)m.ill_by_reason[2], (unsigned long long)m.ill_by_reason[3],
                m.parameters_differ
                    ? ("; " + std::to_string(m.parameters_differ) + " at other parameters").c_str()
                    : "");
  o += b;
  std::snprintf(b, sizeof b,
                "    sample changes: winners by depth %llu, by coverage %llu; coverage by snap "
                "%llu; unexplained %llu\n",
                (unsigned long long)m.winner_by_depth, (unsigned long long)m.winner_by_coverage,
                (unsigned long long)m.coverage_by_snap, (unsigned long long)m.unexplained);
  o += b;
  for (size_t i = 0; i < m.ill_examples.size() && i < 5; ++i)
    o += "    ill-conditioned: " + m.ill_examples[i] + "\n";
  return o;
}

}  // namespace

nlohmann::json dump_diff_model_json(const ModelDiff& m) {
  nlohmann::json q = nlohmann::json::object();
  for (const auto& [name, member] : model_quantities()) {
    const ModelQuantity& x = m.*member;
    q[name] = {{"compared", x.compared},   {"differ", x.differ},
               {"beyond_bound", x.beyond}, {"ill_conditioned", x.ill_conditioned},
               {"max_ratio", x.max_ratio}, {"median_ratio", x.median_ratio},
               {"max_abs", x.max_abs},     {"worst", x.worst}};
  }
  return {{"mode", m.mode},
          {"pixel_note", m.pixel_note},
          {"normal_threshold", m.normal_threshold},
          {"quantities", q},
          {"vertices", m.vertices},
          {"ill_conditioned",
           {{"vertices", m.ill_conditioned_vertices},
            {"collapsed_edge", m.ill_by_reason[0]},
            {"poor_conditioning", m.ill_by_reason[1]},
            {"grazing", m.ill_by_reason[2]},
            {"displaced_fallback", m.ill_by_reason[3]},
            {"examples", m.ill_examples}}},
          {"parameters_differ", m.parameters_differ},
          {"samples",
           {{"winner_by_depth", m.winner_by_depth},
            {"winner_by_coverage", m.winner_by_coverage},
            {"coverage_by_snap", m.coverage_by_snap},
            {"unexplained", m.unexplained}}}};
}

std::string dump_diff_summary(const DumpDiffResult& r, const std::string& na,
                              const std::string& nb) {
  std::string o;
  char b[400];
  o += "dump-diff " + na + " vs " + nb + "\n";
  for (const std::string& d : r.info_differences) o += "  note: " + d + "\n";
  std::snprintf(b, sizeof b, "  %-8s %-10s %s\n", "stage", "status", "counts");
  o += b;
  const LeafStageDiff& l = r.leaves;
  std::snprintf(b, sizeof b,
                "  %-8s %-10s %llu vs %llu leaves, %llu matched, %llu only in A, %llu only in "
                "B, %llu outcome and %llu field mismatches; %zu divergent regions (%llu "
                "explained, %llu failed)\n",
                "leaves", dump_diff_status_name(l.status), (unsigned long long)l.leaves_a,
                (unsigned long long)l.leaves_b, (unsigned long long)l.matched,
                (unsigned long long)l.only_a, (unsigned long long)l.only_b,
                (unsigned long long)l.outcome_mismatch, (unsigned long long)l.field_mismatch,
                l.regions.size(), (unsigned long long)l.regions_explained,
                (unsigned long long)l.regions_failed);
  o += b;
  const GridStageDiff& g = r.grids;
  if (g.mixed_precision)
    std::snprintf(b, sizeof b,
                  "  %-8s %-10s %llu grids, %llu vertices (float vs double: relative error), "
                  "%llu dice-rate mismatches, %llu missing; P differs at %llu (max rel %.3g, "
                  "abs %.3g), N at %llu (max rel %.3g); Ci beyond tolerance at %llu\n",
                  "grids", dump_diff_status_name(g.status), (unsigned long long)g.grids_compared,
                  (unsigned long long)g.vertices_compared, (unsigned long long)g.dice_rate_mismatch,
                  (unsigned long long)g.missing_grids, (unsigned long long)g.p_differ, g.max_p_rel,
                  g.max_p_abs, (unsigned long long)g.n_differ, g.max_n_rel,
                  (unsigned long long)g.color_over);
  else
    std::snprintf(b, sizeof b,
                  "  %-8s %-10s %llu grids, %llu vertices, %llu dice-rate and %llu flag "
                  "mismatches, %llu missing; P differs at %llu (max %lld ulps, abs %.3g; %llu "
                  "beyond), N at %llu (max %lld ulps; %llu beyond); u/v at %llu; Ci at %llu (max "
                  "%.3g; %llu beyond); Oi beyond at %llu\n",
                  "grids", dump_diff_status_name(g.status), (unsigned long long)g.grids_compared,
                  (unsigned long long)g.vertices_compared, (unsigned long long)g.dice_rate_mismatch,
                  (unsigned long long)g.flags_mismatch, (unsigned long long)g.missing_grids,
                  (unsigned long long)g.p_differ, (long long)g.max_p_ulps, g.max_p_abs,
                  (unsigned long long)g.p_over, (unsigned long long)g.n_differ,
                  (long long)g.max_n_ulps, (unsigned long long)g.n_over,
                  (unsigned long long)g.uv_differ, (unsigned long long)g.color_differ,
                  g.max_color_abs, (unsigned long long)g.color_over,
                  (unsigned long long)g.opacity_over);
  o += b;
  const SampleStageDiff& s = r.samples;
  if (!s.comparable)
    std::snprintf(b, sizeof b, "  %-8s %-10s not comparable\n", "samples",
                  dump_diff_status_name(s.status));
  else
    std::snprintf(b, sizeof b,
                  "  %-8s %-10s %llu samples: coverage A-only %llu, B-only %llu; winner %llu (id "
                  "%llu); "
                  "depth %llu (max %lld ulps; %llu beyond); colour %llu (max %.3g; %llu beyond); "
                  "%llu explained, %llu failed\n",
                  "samples", dump_diff_status_name(s.status), (unsigned long long)s.samples,
                  (unsigned long long)s.coverage_a_only, (unsigned long long)s.coverage_b_only,
                  (unsigned long long)s.winner_differ, (unsigned long long)s.id_differ,
                  (unsigned long long)s.depth_differ, (long long)s.max_depth_ulps,
                  (unsigned long long)s.depth_over, (unsigned long long)s.color_differ,
                  s.max_color_abs, (unsigned long long)s.color_over,
                  (unsigned long long)s.explained, (unsigned long long)s.failed);
  o += b;
  if (r.model.active) o += model_summary(r.model);
  size_t shown = 0;
  for (const LeafRegion& reg : l.regions) {
    if (shown++ >= 10) break;
    std::snprintf(b, sizeof b, "    region prim %u [%g,%g]x[%g,%g]: %s: %s\n", reg.prim_id,
                  double(reg.u0), double(reg.u1), double(reg.v0), double(reg.v1),
                  reg.explained ? "explained" : "FAILED", reg.reason.c_str());
    o += b;
  }
  for (const auto* v : {&l.examples, &g.examples, &s.examples}) {
    size_t n = 0;
    for (const std::string& e : *v) {
      if (n++ >= 5) break;
      o += "    " + e + "\n";
    }
  }
  o += std::string("  verdict: ") + dump_diff_status_name(r.status) + "\n";
  return o;
}

nlohmann::json dump_diff_to_json(const DumpDiffResult& r) {
  nlohmann::json j;
  j["check"] = "dump_diff";
  j["status"] = dump_diff_status_name(r.status);
  j["exit_status"] = r.exit_status();
  j["info_differences"] = r.info_differences;
  if (r.model.active) j["model"] = dump_diff_model_json(r.model);
  const LeafStageDiff& l = r.leaves;
  nlohmann::json regions = nlohmann::json::array();
  for (const LeafRegion& reg : l.regions)
    regions.push_back({{"prim_id", reg.prim_id},
                       {"uv", {reg.u0, reg.u1, reg.v0, reg.v1}},
                       {"area_a", reg.area_a},
                       {"area_b", reg.area_b},
                       {"leaves_a", reg.leaves_a},
                       {"leaves_b", reg.leaves_b},
                       {"explained", reg.explained},
                       {"reason", reg.reason}});
  j["leaves"] = {{"status", dump_diff_status_name(l.status)},
                 {"leaves_a", l.leaves_a},
                 {"leaves_b", l.leaves_b},
                 {"matched", l.matched},
                 {"only_a", l.only_a},
                 {"only_b", l.only_b},
                 {"outcome_mismatch", l.outcome_mismatch},
                 {"field_mismatch", l.field_mismatch},
                 {"metric_differences", l.metric_differences},
                 {"regions_explained", l.regions_explained},
                 {"regions_failed", l.regions_failed},
                 {"regions", regions},
                 {"examples", l.examples}};
  const GridStageDiff& g = r.grids;
  j["grids"] = {{"status", dump_diff_status_name(g.status)},
                {"mixed_precision", g.mixed_precision},
                {"grids_compared", g.grids_compared},
                {"missing_grids", g.missing_grids},
                {"dice_rate_mismatch", g.dice_rate_mismatch},
                {"flags_mismatch", g.flags_mismatch},
                {"vertices_compared", g.vertices_compared},
                {"P",
                 {{"differ", g.p_differ},
                  {"beyond_tolerance", g.p_over},
                  {"max_ulps", g.max_p_ulps},
                  {"max_abs", g.max_p_abs},
                  {"max_rel", g.max_p_rel}}},
                {"N",
                 {{"differ", g.n_differ},
                  {"beyond_tolerance", g.n_over},
                  {"max_ulps", g.max_n_ulps},
                  {"max_abs", g.max_n_abs},
                  {"max_rel", g.max_n_rel}}},
                {"uv_differ", g.uv_differ},
                {"Ci",
                 {{"differ", g.color_differ},
                  {"beyond_tolerance", g.color_over},
                  {"max_abs", g.max_color_abs}}},
                {"Oi", {{"differ", g.opacity_differ}, {"beyond_tolerance", g.opacity_over}}},
                {"examples", g.examples}};
  const SampleStageDiff& s = r.samples;
  j["samples"] = {{"status", dump_diff_status_name(s.status)},
                  {"comparable", s.comparable},
                  {"samples", s.samples},
                  {"coverage_a_only", s.coverage_a_only},
                  {"coverage_b_only", s.coverage_b_only},
                  {"winner_differ", s.winner_differ},
                  {"id_differ", s.id_differ},
                  {"depth_differ", s.depth_differ},
                  {"depth_beyond_tolerance", s.depth_over},
                  {"max_depth_ulps", s.max_depth_ulps},
                  {"color_differ", s.color_differ},
                  {"color_beyond_tolerance", s.color_over},
                  {"max_color_abs", s.max_color_abs},
                  {"explained", s.explained},
                  {"within_tolerance", s.within_tolerance},
                  {"failed", s.failed},
                  {"examples", s.examples}};
  return j;
}

}  // namespace reyes
