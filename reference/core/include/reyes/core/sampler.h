// Sample positions, times and lens positions: pure functions of (pixel, sample index, seed),
// identical on the host and the device (DESIGN.md section 4).
#pragma once

#include <cstdint>

#include "reyes/core/fixed_point.h"
#include "reyes/core/hash.h"

namespace reyes {

// How time and lens positions vary between pixels (the paper's three strategies).
enum class TimeLensStrategy : int32_t {
  kCoherent = 0,    // sample index s has the same (time, lens) in every pixel
  kRandom = 1,      // independent per pixel and sample
  kRepetitive = 2,  // a random pattern repeated over k x k pixel tiles
};

struct SamplerParams {
  int strata_x = 4, strata_y = 4;  // samples per pixel = strata_x * strata_y
  uint32_t seed = 0;
  bool jitter = true;
  TimeLensStrategy time_lens = TimeLensStrategy::kRandom;
  int repeat_tile = 4;  // k, for kRepetitive
  REYES_HDI int spp() const { return strata_x * strata_y; }
};

// One sample: position in fixed point (1/256 px), time in [0,1), lens position in [0,1)^2.
struct SampleRecord {
  int32_t x, y;
  float time, lens_u, lens_v;
};

enum SampleDimension : uint32_t {
  kDimX = 0,
  kDimY = 1,
  kDimTime = 2,
  kDimLensU = 3,
  kDimLensV = 4
};

// Position of sample s of pixel (px, py) in fixed point (1/256 px): stratified, jittered.
REYES_HDI void sample_position(const SamplerParams& p, int px, int py, int s, int32_t& x,
                               int32_t& y) {
  const int sx = s % p.strata_x, sy = s / p.strata_x;
  float jx = 0.5f, jy = 0.5f;
  if (p.jitter) {
    jx = unit_float(hash5(uint32_t(px), uint32_t(py), uint32_t(s), p.seed, kDimX));
    jy = unit_float(hash5(uint32_t(px), uint32_t(py), uint32_t(s), p.seed, kDimY));
  }
  // Stratum offset in fixed-point units, always inside [0, kSubpixel) of the pixel.
  int32_t ox = int32_t((float(sx) + jx) * (float(kSubpixel) / float(p.strata_x)));
  int32_t oy = int32_t((float(sy) + jy) * (float(kSubpixel) / float(p.strata_y)));
  // Rounding down may land one unit inside the previous stratum: keep each sample in its own.
  const int32_t lo_x = (sx * kSubpixel + p.strata_x - 1) / p.strata_x;
  const int32_t lo_y = (sy * kSubpixel + p.strata_y - 1) / p.strata_y;
  ox = ox < lo_x ? lo_x : ox;
  oy = oy < lo_y ? lo_y : oy;
  ox = ox < kSubpixel ? ox : kSubpixel - 1;
  oy = oy < kSubpixel ? oy : kSubpixel - 1;
  x = int32_t(px) * kSubpixel + ox;
  y = int32_t(py) * kSubpixel + oy;
}

REYES_HDI SampleRecord make_sample(const SamplerParams& p, int px, int py, int s) {
  SampleRecord r;
  sample_position(p, px, py, s, r.x, r.y);
  uint32_t tx = uint32_t(px), ty = uint32_t(py);
  if (p.time_lens == TimeLensStrategy::kCoherent) {
    tx = 0;
    ty = 0;
  } else if (p.time_lens == TimeLensStrategy::kRepetitive) {
    tx = uint32_t(px % p.repeat_tile);
    ty = uint32_t(py % p.repeat_tile);
  }
  r.time = unit_float(hash5(tx, ty, uint32_t(s), p.seed, kDimTime));
  r.lens_u = unit_float(hash5(tx, ty, uint32_t(s), p.seed, kDimLensU));
  r.lens_v = unit_float(hash5(tx, ty, uint32_t(s), p.seed, kDimLensV));
  return r;
}

}  // namespace reyes
