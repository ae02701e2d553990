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
  j["dice"] = {{"grids", s.grids},
               {"vertices", s.vertices},
               {"micropolygons", s.micropolygons},
               {"displaced_outside_bound", s.displaced_outside_bound}};
  j["sample"] = {{"samples_total", s.samples_total},
                 {"samples_tested", s.samples_tested},
                 {"samples_hit", s.samples_hit},
                 {"sample_test_efficiency", sample_test_efficiency(s)},
                 {"samples_covered", s.samples_covered},
                 {"micropolygons_outside_guard_band", s.micropolygons_outside_guard_band}};
  j["time_ms"] = s.stage_ms;
  j["time_ms"]["total"] = s.total_ms;
  j["peak_rss_bytes"] = s.peak_rss_bytes;
  j["device"] = s.device;
  j["frame_ms"] = s.frame_ms;
  if (!s.counters.empty()) j["counters"] = s.counters;
  return j;
}

nlohmann::json settings_json(const RenderSettings& s) {
  nlohmann::json j = {{"backend", backend_name(s.backend)},
                      {"precision", precision_name(s.precision)},
                      {"rasterizer", rasterizer_name(s.rasterizer)},
                      {"sampler", time_lens_name(s.time_lens)},
                      {"seed", s.seed},
                      {"moments", s.moments}};
  if (s.backend == Backend::kCpu) j["threads"] = s.threads;
  if (s.backend == Backend::kGpu)
    j["gpu"] = {
        {"schedule", gpu_schedule_name(s.gpu.schedule)}, {"device", s.gpu.device},
        {"min_blocks", s.gpu.megakernel_min_blocks},     {"sample_table", s.gpu.sample_table},
        {"resolve", gpu_resolve_name(s.gpu.resolve)},    {"filter", gpu_filter_name(s.gpu.filter)},
        {"initial_capacity", s.gpu.initial_capacity}};
  return j;
}

}  // namespace reyes
