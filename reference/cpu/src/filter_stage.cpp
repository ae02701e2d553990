// Filter: reconstructs pixels from the resolved samples with the scene's PixelFilter. The
// per-pixel work is the shared filter_pixel / finish_pixel (reyes/core/pixel_pipeline.h); this
// file is the CPU's loop over pixels and its view of the sample buffer.
#include <tbb/parallel_for.h>

#include "filter.h"
#include "reyes/core/pixel_pipeline.h"
#include "reyes/core/rasterize_moving.h"
#include "reyes/core/records.h"
#include "reyes/frame/frame_setup.h"

namespace reyes {

std::vector<int32_t> sample_table(int W, int H, const SamplerParams& sampler, int row0) {
  const int spp = sampler.spp();
  std::vector<int32_t> xy(size_t(W) * size_t(H) * size_t(spp) * 2);
  tbb::parallel_for(0, H, [&](int y) {
    for (int x = 0; x < W; ++x)
      for (int s = 0; s < spp; ++s) {
        size_t i = ((size_t(y) * W + x) * spp + s) * 2;
        sample_position(sampler, x, row0 + y, s, xy[i], xy[i + 1]);
      }
  });
  return xy;
}

std::vector<float> time_lens_table(int width, int height, const SamplerParams& sampler, int row0) {
  const uint64_t n = time_lens_count(sampler, width, height);
  std::vector<float> table(size_t(n) * 3);
  tbb::parallel_for(uint64_t(0), n, [&](uint64_t i) {
    const SampleTimeLens e = time_lens_entry(sampler, width, i, row0);
    table[size_t(i) * 3 + 0] = e.time;
    table[size_t(i) * 3 + 1] = e.lens_x;
    table[size_t(i) * 3 + 2] = e.lens_y;
  });
  return table;
}

std::vector<uint16_t> time_stratum_table(int width, int height, const SamplerParams& sampler,
                                         int row0) {
  const uint64_t n = time_lens_count(sampler, width, height);
  const uint64_t spp = uint64_t(sampler.spp());
  std::vector<uint16_t> table{};
  table.resize(size_t(n));
  tbb::parallel_for(uint64_t(0), n / spp, [&](uint64_t cell) {
    int px, py, s;
    time_lens_pixel(sampler, width, cell * spp, px, py, s, row0);
    for (int k = 0; k < int(spp); ++k)
      table[size_t(cell * spp + time_stratum(sampler, px, py, k))] = uint16_t(k);
  });
  return table;
}

Image filter_samples(const ResolvedSamples& rs, const RenderOptions& options, bool moments,
                     StageProgress& progress) {
  const int W = rs.width, H = rs.height, spp = rs.sampler.spp();
  Image image(W, H, image_channel_names(moments));
  const std::vector<int32_t> computed =
      rs.sample_xy.empty() ? sample_table(W, H, rs.sampler) : std::vector<int32_t>();
  const SampleBlock view{rs.keys.data(),
                         rs.color.data(),
                         rs.sample_xy.empty() ? computed.data() : rs.sample_xy.data(),
                         0,
                         W,
                         spp};
  const FilterTable table = filter_table_for(options.filter);
  const FilterTableView tv{table.weights.data(), table.tx, table.ty, table.rx, table.ry};
  const float gain = options.exposure_gain, gamma = options.exposure_gamma;
  const size_t nc = size_t(image.channel_count());
  tbb::parallel_for(0, H, [&](int y) {
    for (int x = 0; x < W; ++x) {
      const PixelSums sums = filter_pixel(tv, x, y, W, H, spp, view);
      finish_pixel(sums, x, y, spp, gain, gamma, moments, view,
                   &image.data[(size_t(y) * size_t(W) + size_t(x)) * nc]);
    }
    progress.advance();
  });
  return image;
}

}  // namespace reyes
