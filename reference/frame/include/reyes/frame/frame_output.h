// What rendering one frame produces, whatever the backend: the image, the counts and times,
// and (when asked for) every stage's records.
#pragma once

#include "reyes/frame/image.h"
#include "reyes/frame/render_stats.h"
#include "reyes/frame/stage_data.h"

namespace reyes {

struct FrameOutput {
  Image image;  // R G B A Z (+ moments)
  RenderStats stats;
  StageData stages;  // filled when RenderSettings::keep_stage_data
};

}  // namespace reyes
