// dump-diff's filter stage under the error model (docs/verification.md section 7): each
// backend's image pixel against the other's, within what the filter makes of the two sample
// buffers' differences. filter_pixel sums in double in a fixed order, so a pixel differs from
// another backend's only through its samples (their colours and coverage, each judged by the
// sample stage) and the pixel's conversion to float: |I_A - I_B| <= gain * sum w |c_A - c_B| /
// sum w + 2 u (|I_A| + |I_B|). A filter that weighs, reaches or normalises differently on one
// side fails it.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dump_diff_internal.h"
#include "reyes/core/float_error.h"
#include "reyes/core/sampler.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/scene/scene.h"

namespace reyes::dump_diff_detail {

namespace {

// Sum over the samples in the filter's reach of pixel (x, y) of w |A - B| per channel (R G B
// and coverage), and the weight sum.
void filtered_difference(const StageData& a, const StageData& b, const FilterTable& t, int x, int y,
                         double diff[4], double& wsum) {
  const int width = a.info.width, height = a.info.height, spp = a.info.sampler.spp();
  const int table_w = 2 * t.tx + 1;
  wsum = 0;
  for (int c = 0; c < 4; ++c) diff[c] = 0;
  for (int ny = std::max(0, y - t.ry); ny <= std::min(height - 1, y + t.ry); ++ny)
    for (int nx = std::max(0, x - t.rx); nx <= std::min(width - 1, x + t.rx); ++nx)
      for (int s = 0; s < spp; ++s) {
        int32_t sx, sy;
        sample_position(a.info.sampler, nx, ny, s, sx, sy);
        const int ix = (nx - x) * kSubpixel + (sx - nx * kSubpixel) - kSubpixel / 2;
        const int iy = (ny - y) * kSubpixel + (sy - ny * kSubpixel) - kSubpixel / 2;
        if (ix < -t.tx || ix > t.tx || iy < -t.ty || iy > t.ty) continue;
        const double w = t.weights[size_t(iy + t.ty) * size_t(table_w) + size_t(ix + t.tx)];
        if (w == 0) continue;
        wsum += w;
        const size_t i = (size_t(ny) * size_t(width) + size_t(nx)) * size_t(spp) + size_t(s);
        const SampleDumpRecord &p = a.samples[i], &q = b.samples[i];
        const bool hp = p.key != kEmptyKey, hq = q.key != kEmptyKey;
        for (int c = 0; c < 3; ++c)
          diff[c] +=
              w * std::fabs((hp ? double(p.color[c]) : 0.0) - (hq ? double(q.color[c]) : 0.0));
        diff[3] += w * double(hp != hq);
      }
}

}  // namespace

void diff_pixels_model(const StageData& a, const StageData& b, const Image& ia, const Image& ib,
                       const Scene& scene, DumpDiffResult& r) {
  ModelDiff& m = r.model;
  if (r.incomparable || ia.width != a.info.width || ib.width != b.info.width ||
      ia.height != a.info.height || ib.height != b.info.height)
    return;
  const float gain = scene.options.exposure_gain, gamma = scene.options.exposure_gamma;
  if (gamma != 1.0f) {
    m.pixel_note = "Exposure gamma is not 1: the filter stage is not compared";
    return;
  }
  const FilterTable t = filter_table_for(scene.options.filter);
  const int channel[4] = {ia.channel_index("R"), ia.channel_index("G"), ia.channel_index("B"),
                          ia.channel_index("A")};
  const int channel_b[4] = {ib.channel_index("R"), ib.channel_index("G"), ib.channel_index("B"),
                            ib.channel_index("A")};
  for (int c = 0; c < 4; ++c)
    if (channel[c] < 0 || channel_b[c] < 0) return;
  const double u = float_error::kFloatU;
  for (int y = 0; y < ia.height; ++y)
    for (int x = 0; x < ia.width; ++x) {
      double diff[4], wsum;
      filtered_difference(a, b, t, x, y, diff, wsum);
      for (int c = 0; c < 4; ++c) {
        const double pa = ia.at(x, y, channel[c]), pb = ib.at(x, y, channel_b[c]);
        const double spread = wsum > 0 ? diff[c] / wsum : 0.0;
        const double bound = (c < 3 ? std::fabs(gain) : 1.0) * spread * (1 + 1e-6) +
                             float_error::gamma(2, u) * (std::fabs(pa) + std::fabs(pb));
        note(m.pixel, std::fabs(pa - pb), bound, [&] {
          char buf[64];
          std::snprintf(buf, sizeof buf, "pixel (%d,%d) channel %c", x, y, "RGBA"[c]);
          return std::string(buf);
        });
      }
    }
  finish(m.pixel);
  if (m.pixel.beyond) r.status = worst(r.status, DumpDiffStatus::kFail);
}

}  // namespace reyes::dump_diff_detail
