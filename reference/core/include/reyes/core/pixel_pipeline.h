// Filter and finish one pixel, written once for every backend's filter loop: the weighted sum of
// the samples around the pixel through the tabulated pixel filter, then the pixel itself
// (normalized RGBA with Exposure applied, Z of its nearest sample, and the moments of its
// exposed sample values). The sums run in a fixed order in double, so every backend that feeds
// the same samples gets the same bits.
#pragma once

#include <cfloat>
#include <cmath>
#include <cstdint>

#include "reyes/core/fixed_point.h"
#include "reyes/core/hd.h"

namespace reyes {

// The pixel filter tabulated at whole fixed-point offsets (built by the frame layer,
// filter_table_for): weights[(iy + ty) * (2 tx + 1) + ix + tx], |ix| <= tx, |iy| <= ty, in
// 1/256 px from the pixel centre; rx, ry: its reach in whole pixels.
struct FilterTableView {
  const float* weights;
  int tx, ty, rx, ry;
};

struct PixelSums {
  double wsum = 0;               // filter weight of every sample in reach
  double acc[4] = {0, 0, 0, 0};  // weighted R G B of covered samples, and their weight (A)
};

// `samples` answers, for sample s of pixel (nx, ny):
//   offset(nx, ny, s, ox, oy, covered): its position inside the pixel (0..255 in x and y) and
//     whether a micropolygon covers it;
//   color(nx, ny, s, rgb): its colour (asked only for covered samples of non-zero weight).
template <typename Samples>
REYES_HDI PixelSums filter_pixel(const FilterTableView& t, int x, int y, int width, int height,
                                 int spp, const Samples& samples) {
  PixelSums p;
  const int table_w = 2 * t.tx + 1;
  for (int ny = y - t.ry; ny <= y + t.ry; ++ny) {
    if (ny < 0 || ny >= height) continue;
    for (int nx = x - t.rx; nx <= x + t.rx; ++nx) {
      if (nx < 0 || nx >= width) continue;
      for (int s = 0; s < spp; ++s) {
        int ox, oy;
        bool covered;
        samples.offset(nx, ny, s, ox, oy, covered);
        const int ix = (nx - x) * kSubpixel + ox - kSubpixel / 2;
        const int iy = (ny - y) * kSubpixel + oy - kSubpixel / 2;
        if (ix < -t.tx || ix > t.tx || iy < -t.ty || iy > t.ty) continue;
        const float w = load_readonly(t.weights + (iy + t.ty) * table_w + (ix + t.tx));
        if (w == 0.0f) continue;
        p.wsum += w;
        if (!covered) continue;
        float rgb[3];
        samples.color(nx, ny, s, rgb);
        p.acc[0] += double(w) * rgb[0];
        p.acc[1] += double(w) * rgb[1];
        p.acc[2] += double(w) * rgb[2];
        p.acc[3] += w;
      }
    }
  }
  return p;
}

// RenderMan's Exposure gain gamma on one colour channel.
REYES_HDI float expose(float v, float gain, float gamma) {
  v = v * gain;
  if (gamma != 1.0f) v = v > 0 ? std::pow(v, 1.0f / gamma) : 0.0f;
  return v;
}

// The channels finish_pixel writes: R G B A Z, and with moments the seven below.
REYES_HDI constexpr int pixel_channel_count(bool moments) {
  return moments ? 12 : 5;
}

// Writes the pixel to out[]: R G B A, Z (the nearest covered sample of the pixel, FLT_MAX when
// none), then with `moments` R.sum R.sumsq G.sum G.sumsq B.sum B.sumsq count over the pixel's
// own samples, of the exposed values (the quantity the image shows; uncovered samples are 0).
// `samples` answers coverage(x, y, s, depth) (covered, and then its depth) and
// color(x, y, s, rgb). Returns the number of covered samples in the pixel.
template <typename Samples>
REYES_HDI unsigned finish_pixel(const PixelSums& p, int x, int y, int spp, float gain, float gamma,
                                bool moments, const Samples& samples, float* out) {
  for (int c = 0; c < 4; ++c) out[c] = p.wsum > 0 ? float(p.acc[c] / p.wsum) : 0.0f;
  for (int c = 0; c < 3; ++c) out[c] = expose(out[c], gain, gamma);
  unsigned covered_count = 0;
  float zmin = FLT_MAX;
  double sum[3] = {0, 0, 0}, sumsq[3] = {0, 0, 0};
  for (int s = 0; s < spp; ++s) {
    float d = 0.0f;
    const bool covered = samples.coverage(x, y, s, d);
    covered_count += covered ? 1u : 0u;
    if (covered && d < zmin) zmin = d;
    if (!moments) continue;
    float rgb[3] = {0.0f, 0.0f, 0.0f};
    if (covered) samples.color(x, y, s, rgb);
    for (int c = 0; c < 3; ++c) {
      const double v = covered ? expose(rgb[c], gain, gamma) : 0.0f;
      sum[c] += v;
      sumsq[c] += v * v;
    }
  }
  out[4] = zmin;
  if (moments) {
    for (int c = 0; c < 3; ++c) {
      out[5 + 2 * c] = float(sum[c]);
      out[6 + 2 * c] = float(sumsq[c]);
    }
    out[11] = float(spp);
  }
  return covered_count;
}

}  // namespace reyes
