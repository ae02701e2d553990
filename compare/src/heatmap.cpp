#include "reyes/compare/heatmap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "reyes/io/image_io.h"

namespace reyes {

namespace {

// matplotlib "inferno" sampled at 0, 1/8, ..., 1 (sRGB bytes); interpolated linearly.
constexpr unsigned char kInferno[9][3] = {{0, 0, 4},      {31, 12, 72},   {85, 15, 109},
                                          {136, 34, 106}, {186, 54, 85},  {227, 89, 51},
                                          {249, 140, 10}, {249, 201, 50}, {252, 255, 164}};

}  // namespace

std::array<unsigned char, 3> inferno_color(float t) {
  if (std::isnan(t)) return kHeatmapNonFiniteColor;
  t = std::clamp(t, 0.0f, 1.0f);
  float f = t * 8.0f;
  int i = std::min(int(f), 7);
  float u = f - float(i);
  std::array<unsigned char, 3> c{};
  for (int k = 0; k < 3; ++k)
    c[size_t(k)] = (unsigned char)std::lround(float(kInferno[i][k]) * (1.0f - u) +
                                              float(kInferno[i + 1][k]) * u);
  return c;
}

float heatmap_scale(const std::vector<float>& errors, float floor_value) {
  float m = 0.0f;
  for (float e : errors)
    if (std::isfinite(e)) m = std::max(m, e);
  if (std::isfinite(floor_value)) m = std::max(m, floor_value);
  return m > 0.0f ? m : 1.0f;
}

std::vector<unsigned char> error_heatmap_rgb(const std::vector<float>& errors, int width,
                                             int height, float max_value) {
  if (width < 0 || height < 0 || errors.size() != size_t(width) * size_t(height))
    throw std::invalid_argument("error_heatmap_rgb: error map does not match its size");
  if (!(max_value > 0.0f) || !std::isfinite(max_value)) max_value = 1.0f;
  std::vector<unsigned char> rgb(errors.size() * 3);
  for (size_t i = 0; i < errors.size(); ++i) {
    float e = errors[i];
    auto c = std::isfinite(e) ? inferno_color(e / max_value) : kHeatmapNonFiniteColor;
    rgb[i * 3 + 0] = c[0];
    rgb[i * 3 + 1] = c[1];
    rgb[i * 3 + 2] = c[2];
  }
  return rgb;
}

std::string heatmap_legend(float max_value) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "heatmap (inferno, per-pixel max |test-ref|): black = 0, purple = %.3g, "
                "orange = %.3g, pale yellow >= %.3g; green = NaN/Inf",
                double(max_value) * 0.375, double(max_value) * 0.75, double(max_value));
  return buf;
}

std::vector<unsigned char> diff_x16_rgb(const Image& test, const Image& reference, float gain) {
  if (test.width != reference.width || test.height != reference.height)
    throw std::invalid_argument("diff_x16_rgb: image sizes differ");
  const char* names[3] = {"R", "G", "B"};
  int ti[3], ri[3];
  int present = 0;
  for (int k = 0; k < 3; ++k) {
    ti[k] = test.channel_index(names[k]);
    ri[k] = reference.channel_index(names[k]);
    if (ti[k] < 0 || ri[k] < 0)
      ti[k] = ri[k] = -1;
    else
      ++present;
  }
  if (present == 0 && test.channel_count() >= 1 && reference.channel_count() >= 1) {
    // No colour channel in common: show the first channel (e.g. Z) as grey.
    ti[0] = ti[1] = ti[2] = 0;
    ri[0] = ri[1] = ri[2] = 0;
  }
  size_t npix = size_t(test.width) * size_t(test.height);
  std::vector<unsigned char> rgb(npix * 3, 0);
  for (int y = 0; y < test.height; ++y)
    for (int x = 0; x < test.width; ++x) {
      size_t i = size_t(y) * size_t(test.width) + size_t(x);
      bool bad = false;
      unsigned char px[3] = {0, 0, 0};
      for (int k = 0; k < 3; ++k) {
        if (ti[k] < 0) continue;
        float a = test.at(x, y, ti[k]), b = reference.at(x, y, ri[k]);
        if (!std::isfinite(a) || !std::isfinite(b)) {
          if (!(a == b || (std::isnan(a) && std::isnan(b)))) bad = true;
          continue;
        }
        px[k] = srgb_byte(std::fabs(a - b) * gain);
      }
      if (bad) {
        px[0] = 255;
        px[1] = 0;
        px[2] = 255;
      }
      rgb[i * 3 + 0] = px[0];
      rgb[i * 3 + 1] = px[1];
      rgb[i * 3 + 2] = px[2];
    }
  return rgb;
}

}  // namespace reyes
