// RenderMan's pixel filter functions, shared by the reference's filter stage and the GPU's
// filter kernel (one definition, so both weigh samples with the same formula).
#pragma once

#include <cmath>
#include <cstdint>

#include "reyes/core/hd.h"

namespace reyes {

enum class FilterType : int32_t { kBox = 0, kTriangle = 1, kGaussian = 2, kCatmullRom = 3 };

// PixelFilter "type" xwidth ywidth: plain data, read by the device too.
struct PixelFilter {
  FilterType type = FilterType::kGaussian;  // the RenderMan default: gaussian 2 2
  float xwidth = 2, ywidth = 2;
};

// Weight of a sample at offset (x, y) from the pixel centre, in pixels. The support is
// half-open, [-xwidth/2, xwidth/2) x [-ywidth/2, ywidth/2), like the rasterizer's top-left
// rule: a sample exactly on the boundary between two supports counts in one of them only, so
// a box filter one pixel wide weighs exactly the samples inside its pixel (offsets 0..255).
REYES_HDI float pixel_filter_weight(const PixelFilter& f, float x, float y) {
  const float hx = f.xwidth * 0.5f, hy = f.ywidth * 0.5f;
  if (x < -hx || x >= hx || y < -hy || y >= hy) return 0.0f;
  switch (f.type) {
    case FilterType::kBox:
      return 1.0f;
    case FilterType::kTriangle:
      return (1.0f - std::fabs(x) / hx) * (1.0f - std::fabs(y) / hy);
    case FilterType::kCatmullRom: {
      // RenderMan's radial Catmull-Rom.
      float r = std::sqrt(x * x + y * y);
      float r2 = r * r, r3 = r2 * r;
      if (r < 1.0f) return 1.5f * r3 - 2.5f * r2 + 1.0f;
      if (r < 2.0f) return -0.5f * r3 + 2.5f * r2 - 4.0f * r + 2.0f;
      return 0.0f;
    }
    case FilterType::kGaussian:
    default: {
      float gx = 2.0f * x / f.xwidth, gy = 2.0f * y / f.ywidth;
      return std::exp(-2.0f * (gx * gx + gy * gy));
    }
  }
}

}  // namespace reyes
