// RenderStats as JSON (`reyes render --stats`, reports).
#pragma once

#include <nlohmann/json.hpp>

#include "reyes/frame/render_stats.h"

namespace reyes {

nlohmann::json stats_to_json(const RenderStats& stats);

}  // namespace reyes
