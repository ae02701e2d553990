// How to render a frame: the settings every backend reads (precision, rasterizer, sampler
// strategy, what to keep), beside the scene. Plain data, no backend types.
#pragma once

#include <cstdint>
#include <functional>

#include "reyes/core/rasterize.h"
#include "reyes/core/sampler.h"

namespace reyes {

enum class Precision { kFloat, kDouble };

struct RenderSettings {
  Precision precision = Precision::kFloat;
  int threads = 0;  // 0: all hardware threads
  Rasterizer rasterizer = Rasterizer::kBoundingBox;
  uint32_t seed = 0;
  TimeLensStrategy time_lens = TimeLensStrategy::kRandom;
  bool moments = false;          // add R.sum R.sumsq ... count channels (reyes diff --welch)
  bool keep_stage_data = false;  // fill FrameOutput::stages (for --dump and the checks)
  // Called with (stage name, fraction done) from the rendering thread; may be empty.
  std::function<void(const char*, double)> progress;
};

}  // namespace reyes
