// What a frame lost or changed, with counts per kind: the scene's warnings and what it skipped
// (from the RIB parser) and what the render dropped (from its stats). One summary for
// --stats, the EXR metadata, the verify report and --strict, so nothing is lost silently.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reyes/compare/report.h"
#include "reyes/frame/render_stats.h"
#include "reyes/scene/scene.h"

namespace reyes {

struct FrameWarnings {
  std::map<std::string, uint64_t> scene;    // Scene::warning_counts: every warning, by request
  std::map<std::string, uint64_t> skipped;  // Scene::skipped: primitives and lights not rendered
  std::map<std::string, uint64_t> render;   // geometry the render dropped, by kind
  bool empty() const { return scene.empty() && skipped.empty() && render.empty(); }
};

// The render kinds: "eye_split_dropped" (leaves past the eye-split limit), "outside_guard_band"
// (micropolygons not sampled), "forced_dice" (leaves diced coarser than the shading rate at
// the split depth limit), "displaced_outside_bound" (vertices displaced past their
// displacementbound). `stats` may be null (before rendering).
FrameWarnings frame_warnings(const Scene& scene, const RenderStats* stats);

// One line per render kind, to print as "reyes COMMAND: warning: LINE".
std::vector<std::string> render_warning_messages(const Scene& scene, const RenderStats& stats);

// "Sphere 12, Surface 1" (empty for an empty map).
std::string warning_counts_text(const std::map<std::string, uint64_t>& counts);

// One line for the EXR header: "skipped: Sphere 12; scene: Sphere 12, Surface 1; render: ...".
std::string warnings_metadata(const FrameWarnings& w);

nlohmann::json warnings_to_json(const FrameWarnings& w);

// The verify report's "warnings" check: warn when the scene skipped a primitive or light (the
// images checked are not of the scene as written), pass otherwise; the metrics list every kind
// with its count, the render kinds per backend (`renders`: backend name, its stats).
ReportCheck warnings_check(const Scene& scene,
                           const std::vector<std::pair<std::string, const RenderStats*>>& renders);

}  // namespace reyes
