// The CPU filter stage: pixel reconstruction from the resolved sample buffer.
#pragma once

#include <cstdint>
#include <vector>

#include "reyes/core/sampler.h"
#include "reyes/frame/image.h"
#include "reyes/frame/progress.h"
#include "reyes/scene/scene.h"

namespace reyes {

struct ResolvedSamples {
  int width = 0, height = 0;
  SamplerParams sampler;
  std::vector<uint64_t> keys;      // visibility keys (kEmptyKey when uncovered)
  std::vector<float> color;        // 3 per sample (0 when uncovered)
  std::vector<int32_t> sample_xy;  // fixed-point positions, 2 per sample (see sample_table)
};

// Every sample's fixed-point (x, y), pixel-major: computed once per frame and shared by
// Sample and Filter.
std::vector<int32_t> sample_table(int width, int height, const SamplerParams& sampler);

// The frame's time/lens pattern (time_lens_count entries of time, lens x, lens y): what the
// moving rasterizer reads through RasterTarget::time_lens.
std::vector<float> time_lens_table(int width, int height, const SamplerParams& sampler);
// For each pattern cell and time stratum j, the sample whose time lies in stratum j.
std::vector<uint16_t> time_stratum_table(int width, int height, const SamplerParams& sampler);

// Filters to an R G B A Z image (Z: nearest sample depth in the pixel, FLT_MAX when empty),
// applies Exposure, and with `moments` adds R.sum R.sumsq G.sum ... count channels. Counts
// one `progress` item per row.
Image filter_samples(const ResolvedSamples& samples, const RenderOptions& options, bool moments,
                     StageProgress& progress);

}  // namespace reyes
