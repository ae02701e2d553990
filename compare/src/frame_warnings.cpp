#include "reyes/compare/frame_warnings.h"

namespace reyes {

FrameWarnings frame_warnings(const Scene& scene, const RenderStats* stats) {
  FrameWarnings w;
  w.scene = scene.warning_counts;
  w.skipped = scene.skipped;
  if (stats) {
    if (stats->eye_split_dropped) w.render["eye_split_dropped"] = stats->eye_split_dropped;
    if (stats->micropolygons_outside_guard_band)
      w.render["outside_guard_band"] = stats->micropolygons_outside_guard_band;
    if (stats->forced_dice) w.render["forced_dice"] = stats->forced_dice;
    if (stats->displaced_outside_bound)
      w.render["displaced_outside_bound"] = stats->displaced_outside_bound;
  }
  return w;
}

std::vector<std::string> render_warning_messages(const Scene& scene, const RenderStats& stats) {
  std::vector<std::string> lines;
  if (stats.eye_split_dropped)
    lines.push_back(std::to_string(stats.eye_split_dropped) +
                    " leaves crossing the eye plane were dropped at the eye-split limit "
                    "(Option \"limits\" \"eyesplits\" " +
                    std::to_string(scene.options.eye_splits) + ")");
  if (stats.micropolygons_outside_guard_band)
    lines.push_back(std::to_string(stats.micropolygons_outside_guard_band) +
                    " micropolygons outside the rasterizer's guard band were not sampled");
  if (stats.forced_dice)
    lines.push_back(std::to_string(stats.forced_dice) +
                    " leaves were diced coarser than the shading rate at the split depth limit");
  if (stats.displaced_outside_bound)
    lines.push_back(std::to_string(stats.displaced_outside_bound) +
                    " displaced vertices moved farther than their Attribute \"displacementbound\" "
                    "(raise its \"sphere\" radius: geometry culled or split by the smaller bound "
                    "may be missing)");
  return lines;
}

std::string warning_counts_text(const std::map<std::string, uint64_t>& counts) {
  std::string text;
  for (const auto& [kind, count] : counts)
    text += (text.empty() ? "" : ", ") + kind + " " + std::to_string(count);
  return text;
}

std::string warnings_metadata(const FrameWarnings& w) {
  std::string text;
  auto add = [&](const char* label, const std::map<std::string, uint64_t>& counts) {
    if (counts.empty()) return;
    text += (text.empty() ? "" : "; ") + std::string(label) + ": " + warning_counts_text(counts);
  };
  add("skipped", w.skipped);
  add("scene", w.scene);
  add("render", w.render);
  return text.empty() ? "none" : text;
}

nlohmann::json warnings_to_json(const FrameWarnings& w) {
  return {{"scene", w.scene}, {"skipped", w.skipped}, {"render", w.render}};
}

ReportCheck warnings_check(const Scene& scene,
                           const std::vector<std::pair<std::string, const RenderStats*>>& renders) {
  ReportCheck c;
  c.name = "scene and render warnings";
  c.kind = "warnings";
  uint64_t skipped = 0;
  for (const auto& kv : scene.skipped) skipped += kv.second;
  c.verdict = skipped ? Verdict::kWarn : Verdict::kPass;
  c.summary = skipped
                  ? std::to_string(skipped) +
                        " primitive(s) or light(s) of the scene not "
                        "rendered (" +
                        warning_counts_text(scene.skipped) + ")"
                  : std::to_string(scene.warnings.size()) + " scene warning(s), nothing skipped";
  for (const auto& [kind, count] : scene.skipped)
    c.metrics.push_back({"skipped " + kind, std::to_string(count)});
  for (const auto& [kind, count] : scene.warning_counts)
    c.metrics.push_back({"warnings: " + kind, std::to_string(count)});
  nlohmann::json j;
  j["scene"] = warnings_to_json(frame_warnings(scene, nullptr));
  for (const auto& [backend, stats] : renders) {
    const FrameWarnings w = frame_warnings(scene, stats);
    for (const auto& [kind, count] : w.render)
      c.metrics.push_back({"render (" + backend + "): " + kind, std::to_string(count)});
    j["render"][backend] = w.render;
  }
  for (const std::string& line : scene.warnings) c.details += line + "\n";
  c.json = j;
  return c;
}

}  // namespace reyes
