#include "reyes/compare/stats_json.h"

namespace reyes {

nlohmann::json stats_to_json(const RenderStats& s) {
  nlohmann::json j;
  j["bound_split"] = {{"patches_in", s.patches_in},
                      {"bound_tests", s.bound_tests},
                      {"splits", s.splits},
                      {"eye_splits", s.eye_splits},
                      {"max_split_depth", s.max_split_depth},
                      {"forced_dice", s.forced_dice}};
  j["culled"] = {{"frustum", s.culled_frustum},
                 {"backface", s.culled_backface},
                 {"eye_split_dropped", s.eye_split_dropped}};
  j["dice"] = {{"grids", s.grids}, {"vertices", s.vertices}, {"micropolygons", s.micropolygons}};
  j["sample"] = {{"samples_total", s.samples_total},
                 {"samples_tested", s.samples_tested},
                 {"samples_covered", s.samples_covered},
                 {"micropolygons_outside_guard_band", s.micropolygons_outside_guard_band}};
  j["time_ms"] = s.stage_ms;
  j["time_ms"]["total"] = s.total_ms;
  j["peak_rss_bytes"] = s.peak_rss_bytes;
  return j;
}

}  // namespace reyes
