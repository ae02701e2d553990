// Filter: reconstructs pixels from the resolved samples with the scene's PixelFilter.
#include <tbb/parallel_for.h>

#include <cfloat>
#include <cmath>

#include "filter.h"
#include "reyes/core/pixel_filter.h"
#include "reyes/frame/frame_setup.h"

namespace reyes {

std::vector<int32_t> sample_table(int W, int H, const SamplerParams& sampler) {
  const int spp = sampler.spp();
  std::vector<int32_t> xy(size_t(W) * size_t(H) * size_t(spp) * 2);
  tbb::parallel_for(0, H, [&](int y) {
    for (int x = 0; x < W; ++x)
      for (int s = 0; s < spp; ++s) {
        size_t i = ((size_t(y) * W + x) * spp + s) * 2;
        sample_position(sampler, x, y, s, xy[i], xy[i + 1]);
      }
  });
  return xy;
}

Image filter_samples(const ResolvedSamples& rs, const RenderOptions& options, bool moments) {
  std::vector<std::string> names = image_channel_names(moments);
  const int W = rs.width, H = rs.height, spp = rs.sampler.spp();
  Image image(W, H, names);

  // A sample's offset from a pixel centre is a whole number of fixed-point units (positions
  // are k/256 px, centres at 128/256), so the filter is tabulated exactly at that resolution:
  // table[(iy + ty) * (2 tx + 1) + ix + tx] = filter_weight(ix / 256, iy / 256).
  const std::vector<int32_t> computed =
      rs.sample_xy.empty() ? sample_table(W, H, rs.sampler) : std::vector<int32_t>();
  const std::vector<int32_t>& xy = rs.sample_xy.empty() ? computed : rs.sample_xy;
  const PixelFilter& f = options.filter;
  const int tx = int(std::floor(f.xwidth * 0.5f * kSubpixel)),
            ty = int(std::floor(f.ywidth * 0.5f * kSubpixel));
  const int table_w = 2 * tx + 1;
  std::vector<float> table(size_t(table_w) * size_t(2 * ty + 1));
  tbb::parallel_for(-ty, ty + 1, [&](int iy) {
    for (int ix = -tx; ix <= tx; ++ix)
      table[size_t(iy + ty) * table_w + size_t(ix + tx)] =
          pixel_filter_weight(f, float(ix) / float(kSubpixel), float(iy) / float(kSubpixel));
  });
  const int rx = (tx + kSubpixel / 2) / kSubpixel, ry = (ty + kSubpixel / 2) / kSubpixel;
  const float gain = options.exposure_gain, gamma = options.exposure_gamma;
  const int nc = image.channel_count();
  tbb::parallel_for(0, H, [&](int y) {
    for (int x = 0; x < W; ++x) {
      double wsum = 0, acc[4] = {0, 0, 0, 0};
      for (int ny = y - ry; ny <= y + ry; ++ny) {
        if (ny < 0 || ny >= H) continue;
        for (int nx = x - rx; nx <= x + rx; ++nx) {
          if (nx < 0 || nx >= W) continue;
          for (int s = 0; s < spp; ++s) {
            size_t si = (size_t(ny) * W + nx) * spp + s;
            const int ix = xy[si * 2] - (x * kSubpixel + kSubpixel / 2);
            const int iy = xy[si * 2 + 1] - (y * kSubpixel + kSubpixel / 2);
            if (ix < -tx || ix > tx || iy < -ty || iy > ty) continue;
            const float w = table[size_t(iy + ty) * table_w + size_t(ix + tx)];
            if (w == 0.0f) continue;
            wsum += w;
            if (!rs.covered[si]) continue;
            acc[0] += double(w) * rs.color[si * 3];
            acc[1] += double(w) * rs.color[si * 3 + 1];
            acc[2] += double(w) * rs.color[si * 3 + 2];
            acc[3] += w;
          }
        }
      }
      float* px = &image.data[(size_t(y) * W + x) * size_t(nc)];
      for (int c = 0; c < 4; ++c) px[c] = wsum > 0 ? float(acc[c] / wsum) : 0.0f;
      for (int c = 0; c < 3; ++c) {
        float v = px[c] * gain;
        if (gamma != 1.0f) v = v > 0 ? std::pow(v, 1.0f / gamma) : 0.0f;
        px[c] = v;
      }
      float zmin = FLT_MAX;
      double sum[3] = {0, 0, 0}, sumsq[3] = {0, 0, 0};
      for (int s = 0; s < spp; ++s) {
        size_t si = (size_t(y) * W + x) * spp + s;
        if (rs.covered[si] && rs.depth[si] < zmin) zmin = rs.depth[si];
        if (!moments) continue;
        for (int c = 0; c < 3; ++c) {
          // Moments of the exposed sample values: the quantity the image shows.
          float e = rs.color[si * 3 + c] * gain;
          if (gamma != 1.0f) e = e > 0 ? std::pow(e, 1.0f / gamma) : 0.0f;
          const double v = e;
          sum[c] += v;
          sumsq[c] += v * v;
        }
      }
      px[4] = zmin;
      if (moments) {
        for (int c = 0; c < 3; ++c) {
          px[5 + 2 * c] = float(sum[c]);
          px[6 + 2 * c] = float(sumsq[c]);
        }
        px[11] = float(spp);
      }
    }
  });
  return image;
}

}  // namespace reyes
