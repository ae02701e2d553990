// The CPU filter stage: pixel reconstruction from the resolved sample buffer.
#pragma once

#include <cstdint>
#include <vector>

#include "reyes/core/records.h"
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

// Samples of frame rows [y0, ...) in pixel-major buffers, as filter_pixel and finish_pixel read
// them (frame pixel coordinates): the whole frame's, or one bucket row's.
struct SampleBlock {
  const uint64_t* keys;  // visibility keys
  const float* colors;   // 3 per sample
  const int32_t* xy;     // fixed-point frame positions, 2 per sample
  int y0, width, spp;
  size_t index(int px, int py, int s) const {
    return (size_t(py - y0) * size_t(width) + size_t(px)) * size_t(spp) + size_t(s);
  }
  void offset(int px, int py, int s, int& ox, int& oy, bool& is_covered) const {
    const size_t si = index(px, py, s);
    ox = xy[si * 2] - px * kSubpixel;
    oy = xy[si * 2 + 1] - py * kSubpixel;
    is_covered = keys[si] != kEmptyKey;
  }
  bool coverage(int px, int py, int s, float& depth) const {
    const uint64_t key = keys[index(px, py, s)];
    if (key == kEmptyKey) return false;
    depth = key_depth(key);
    return true;
  }
  void color(int px, int py, int s, float rgb[3]) const {
    const float* c = colors + index(px, py, s) * 3;
    rgb[0] = c[0], rgb[1] = c[1], rgb[2] = c[2];
  }
};

// Every sample's fixed-point (x, y), pixel-major: computed once per frame and shared by
// Sample and Filter. `row0`: the tables of a window of `height` rows from frame row row0
// (RasterTarget::row0), whose samples keep their frame positions.
std::vector<int32_t> sample_table(int width, int height, const SamplerParams& sampler,
                                  int row0 = 0);

// The frame's time/lens pattern (time_lens_count entries of time, lens x, lens y): what the
// moving rasterizer reads through RasterTarget::time_lens.
std::vector<float> time_lens_table(int width, int height, const SamplerParams& sampler,
                                   int row0 = 0);
// For each pattern cell and time stratum j, the sample whose time lies in stratum j.
std::vector<uint16_t> time_stratum_table(int width, int height, const SamplerParams& sampler,
                                         int row0 = 0);

// Filters to an R G B A Z image (Z: nearest sample depth in the pixel, FLT_MAX when empty),
// applies Exposure, and with `moments` adds R.sum R.sumsq G.sum ... count channels. Counts
// one `progress` item per row.
Image filter_samples(const ResolvedSamples& samples, const RenderOptions& options, bool moments,
                     StageProgress& progress);

}  // namespace reyes
