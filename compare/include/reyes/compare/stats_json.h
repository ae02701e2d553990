// RenderStats and RenderSettings as JSON (`reyes render --stats`, bench, reports).
#pragma once

#include <nlohmann/json.hpp>

#include "reyes/frame/render_settings.h"
#include "reyes/frame/render_stats.h"

namespace reyes {

nlohmann::json stats_to_json(const RenderStats& stats);
// Every switch of the render: backend, precision, rasterizer, sampler, seed, GPU settings.
nlohmann::json settings_json(const RenderSettings& settings);

}  // namespace reyes
