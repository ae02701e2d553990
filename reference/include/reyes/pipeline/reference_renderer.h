// The CPU reference renderer: Bound/Split, Dice, Shade, Sample, Filter on oneTBB.
// Output is bit-identical for any thread count.
#pragma once

#include <functional>
#include <string>

#include "reyes/io/image.h"
#include "reyes/pipeline/render_stats.h"
#include "reyes/pipeline/stage_data.h"
#include "reyes/scene/scene.h"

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

struct FrameOutput {
  Image image;  // R G B A Z (+ moments)
  RenderStats stats;
  StageData stages;  // filled when keep_stage_data
};

// Sampler parameters for a scene (PixelSamples, Hider jitter) and the settings' seed/strategy.
SamplerParams sampler_for(const Scene& scene, const RenderSettings& settings);

FrameOutput render_reference(const Scene& scene, const RenderSettings& settings);

}  // namespace reyes
