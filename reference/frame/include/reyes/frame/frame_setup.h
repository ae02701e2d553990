// What every renderer derives the same way from a scene and its settings: sampler and split
// parameters, the FrameInfo of its dumps, the image channels, and the process's peak memory.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "reyes/core/sampler.h"
#include "reyes/core/split_decision.h"
#include "reyes/frame/render_settings.h"
#include "reyes/frame/stage_data.h"
#include "reyes/scene/scene.h"

namespace reyes {

// Sampler parameters for a scene (PixelSamples, Hider jitter) and the settings' seed/strategy.
SamplerParams sampler_for(const Scene& scene, const RenderSettings& settings);

template <typename T>
SplitParams<T> split_params_for(const RenderOptions& options);

FrameInfo frame_info_for(const Scene& scene, const RenderSettings& settings,
                         const std::string& backend, const std::string& precision);

// R G B A Z, then with moments R.sum R.sumsq G.sum G.sumsq B.sum B.sumsq count.
std::vector<std::string> image_channel_names(bool moments);

uint64_t peak_rss_bytes();

}  // namespace reyes
