// Sample positions, times and lens positions: pure functions of (pixel, sample index, seed),
// identical on the host and the device (docs/architecture.md, determinism rules).
#pragma once

#include <cmath>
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

// One sample: position in fixed point (1/256 px), time in [0,1) of the shutter, lens position in
// [0,1)^2 (concentric_disk maps it onto the lens).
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

// The fixed-point offset inside its pixel (always in [0, kSubpixel)) of a sample of stratum c
// of n along one axis, at jitter j in [0, 1) of the stratum.
// The first unit of stratum c of n: ceil(c kSubpixel / n).
REYES_HDI int32_t stratum_first_unit(int n, int c) {
  return (c * kSubpixel + n - 1) / n;
}

REYES_HDI int32_t stratum_offset(int n, int c, float j) {
  int32_t o = int32_t((float(c) + j) * (float(kSubpixel) / float(n)));
  // Rounding down may land one unit inside the previous stratum: keep each sample in its own.
  const int32_t lo = stratum_first_unit(n, c);
  o = o < lo ? lo : o;
  return o < kSubpixel ? o : kSubpixel - 1;
}

// Position of sample s of pixel (px, py) in fixed point (1/256 px): stratified, jittered.
REYES_HDI void sample_position(const SamplerParams& p, int px, int py, int s, int32_t& x,
                               int32_t& y) {
  const int sx = s % p.strata_x, sy = s / p.strata_x;
  float jx = 0.5f, jy = 0.5f;
  if (p.jitter) {
    jx = unit_float(hash5(uint32_t(px), uint32_t(py), uint32_t(s), p.seed, kDimX));
    jy = unit_float(hash5(uint32_t(px), uint32_t(py), uint32_t(s), p.seed, kDimY));
  }
  x = int32_t(px) * kSubpixel + stratum_offset(p.strata_x, sx, jx);
  y = int32_t(py) * kSubpixel + stratum_offset(p.strata_y, sy, jy);
}

// The fixed-point offsets stratum_offset can give stratum c of n at any jitter:
// [stratum_low, stratum_high], its clamps and float rounding included (sample_strata_test
// checks every n up to kSubpixel at the jitter's extremes; the offset grows with the jitter).
// Strata narrower than a unit (n > kSubpixel) share units; any offset is then possible.
REYES_HDI int32_t stratum_low(int n, int c) {
  return n > kSubpixel ? 0 : stratum_first_unit(n, c);
}
REYES_HDI int32_t stratum_high(int n, int c) {
  if (n > kSubpixel) return kSubpixel - 1;
  const int32_t h = ((c + 1) * kSubpixel) / n;
  return h < kSubpixel - 1 ? h : kSubpixel - 1;
}

// The units inside its pixel that sample s of any pixel can take: its stratum's bounds along
// both axes. Each bound is below kSubpixel, so the four pack into one 32-bit word (the device
// hands a warp's boxes round by shuffle instead of dividing per placement).
struct StratumBox {
  int32_t lo_x, hi_x, lo_y, hi_y;
};
REYES_HDI StratumBox stratum_box(const SamplerParams& p, int s) {
  const int cx = s % p.strata_x, cy = s / p.strata_x;
  return {stratum_low(p.strata_x, cx), stratum_high(p.strata_x, cx), stratum_low(p.strata_y, cy),
          stratum_high(p.strata_y, cy)};
}
REYES_HDI uint32_t pack_stratum_box(const StratumBox& b) {
  return uint32_t(b.lo_x) | uint32_t(b.hi_x) << 8 | uint32_t(b.lo_y) << 16 | uint32_t(b.hi_y) << 24;
}
REYES_HDI StratumBox unpack_stratum_box(uint32_t w) {
  return {int32_t(w & 0xffu), int32_t(w >> 8 & 0xffu), int32_t(w >> 16 & 0xffu), int32_t(w >> 24)};
}
static_assert(kSubpixel <= 256, "a stratum box packs its bounds into 8 bits each");

// The strata [c0, c1] of n along one axis whose offsets can meet [lo, hi], a range of units
// that meets the pixel (clamped to it): the c with stratum_high(n, c) >= lo and stratum_low(n, c)
// <= hi. The rasterizers test only the samples of strata a micropolygon's bound meets.
struct StratumSpan {
  int c0, c1;
};
REYES_HDI StratumSpan strata_meeting(int n, int64_t lo, int64_t hi) {
  if (n > kSubpixel) return {0, n - 1};
  lo = lo < 0 ? 0 : lo > kSubpixel - 1 ? kSubpixel - 1 : lo;
  hi = hi < 0 ? 0 : hi > kSubpixel - 1 ? kSubpixel - 1 : hi;
  // floor((c + 1) kSubpixel / n) >= lo  <=>  c >= ceil(lo n / kSubpixel) - 1;
  // ceil(c kSubpixel / n) <= hi  <=>  c <= floor(hi n / kSubpixel).
  const int c0 = int((lo * n + kSubpixel - 1) >> kSubpixelBits) - 1;
  const int c1 = int((hi * n) >> kSubpixelBits);
  return {c0 < 0 ? 0 : c0, c1 < n - 1 ? c1 : n - 1};
}

// A permutation of [0, n) chosen by `seed`: cycle-walking a bijection of the k-bit integers
// (2^k >= n) built from invertible steps (xor, multiplication by an odd number, xor-shift),
// until the value falls in [0, n). Distinct i give distinct results.
REYES_HDI uint32_t permute_index(uint32_t i, uint32_t n, uint32_t seed) {
  if (n <= 1) return 0;
  uint32_t mask = n - 1;
  mask |= mask >> 1;
  mask |= mask >> 2;
  mask |= mask >> 4;
  mask |= mask >> 8;
  mask |= mask >> 16;
  const uint32_t a = hash_u32(seed) | 1u, b = hash_u32(seed ^ 0xa511e9b3u);
  const uint32_t c = hash_u32(seed ^ 0x63d83595u) | 1u;
  int bits = 0;
  for (uint32_t m = mask; m; m >>= 1) ++bits;
  const int shift = bits > 1 ? bits / 2 : 1;
  uint32_t x = i;
  do {
    x = (x ^ b) & mask;
    x = (x * a) & mask;
    x ^= x >> shift;
    x = (x * c) & mask;
    x ^= x >> shift;
  } while (x >= n);
  return x;
}

// sin and cos of |x| <= pi/4 by their Taylor polynomials (truncated below 2e-9, under a float
// ulp), written with mul_rn so that host and device round every step alike: libm's and CUDA's
// sinf/cosf differ in the last bit, and a lens position must be the same on both backends.
REYES_HDI void sin_cos_quarter_turn(float x, float& s, float& c) {
  const float x2 = mul_rn(x, x);
  float ps = 1.0f / 362880.0f;  // 1/9!
  ps = mul_rn(ps, x2) - 1.0f / 5040.0f;
  ps = mul_rn(ps, x2) + 1.0f / 120.0f;
  ps = mul_rn(ps, x2) - 1.0f / 6.0f;
  s = x + mul_rn(mul_rn(ps, x2), x);
  float pc = -1.0f / 3628800.0f;  // -1/10!
  pc = mul_rn(pc, x2) + 1.0f / 40320.0f;
  pc = mul_rn(pc, x2) - 1.0f / 720.0f;
  pc = mul_rn(pc, x2) + 1.0f / 24.0f;
  pc = mul_rn(pc, x2) - 0.5f;
  c = 1.0f + mul_rn(pc, x2);
}

// Shirley and Chiu's concentric map of the unit square onto the unit disk (strata stay
// strata: it keeps areas and adjacency). The angle is pi/4 (b / a) or pi/2 - pi/4 (a / b), so
// one quarter-turn sine and cosine serve both wedges.
REYES_HDI void concentric_disk(float u, float v, float& x, float& y) {
  const float a = 2.0f * u - 1.0f, b = 2.0f * v - 1.0f;
  if (a == 0.0f && b == 0.0f) {
    x = y = 0.0f;
    return;
  }
  const float kQuarterPi = 0.785398163397448310f;
  float s, c;
  if (mul_rn(a, a) > mul_rn(b, b)) {
    sin_cos_quarter_turn(mul_rn(kQuarterPi, b / a), s, c);
    x = mul_rn(a, c);
    y = mul_rn(a, s);
  } else {
    sin_cos_quarter_turn(mul_rn(kQuarterPi, a / b), s, c);
    x = mul_rn(b, s);
    y = mul_rn(b, c);
  }
}

// The pattern cell of pixel (px, py) under the strategy: all pixels share cell (0, 0)
// (coherent), pixels a repeat_tile apart share one (repetitive), or each has its own (random).
REYES_HDI void time_lens_cell(const SamplerParams& p, int px, int py, uint32_t& tx, uint32_t& ty) {
  tx = uint32_t(px);
  ty = uint32_t(py);
  if (p.time_lens == TimeLensStrategy::kCoherent) {
    tx = 0;
    ty = 0;
  } else if (p.time_lens == TimeLensStrategy::kRepetitive) {
    const int k = p.repeat_tile > 0 ? p.repeat_tile : 1;
    tx = uint32_t(px % k);
    ty = uint32_t(py % k);
  }
}

// The time stratum (0 .. spp-1) of sample s of pixel (px, py): its time lies in
// [stratum / spp, (stratum + 1) / spp].
REYES_HDI uint32_t time_stratum(const SamplerParams& p, int px, int py, int s) {
  uint32_t tx, ty;
  time_lens_cell(p, px, py, tx, ty);
  return permute_index(uint32_t(s), uint32_t(p.spp()),
                       hash5(tx, ty, 0xffffffffu, p.seed, kDimTime));
}

// Sample s of pixel (px, py): its position, and its time and lens position by the strategy.
// Times are stratified over the shutter and lens positions over the lens (spp strata each,
// assigned to the samples by independent permutations), jittered within their strata, so every
// pixel's samples cover the shutter and the lens evenly; the strategy decides which pixels share
// a pattern: all (coherent), none (random), those a repeat_tile apart (repetitive).
REYES_HDI SampleRecord make_sample(const SamplerParams& p, int px, int py, int s) {
  SampleRecord r;
  sample_position(p, px, py, s, r.x, r.y);
  uint32_t tx, ty;
  time_lens_cell(p, px, py, tx, ty);
  const uint32_t n = uint32_t(p.spp());
  const uint32_t ts = time_stratum(p, px, py, s);
  const uint32_t ls = permute_index(uint32_t(s), n, hash5(tx, ty, 0xffffffffu, p.seed, kDimLensU));
  float jt = 0.5f, ju = 0.5f, jv = 0.5f;
  if (p.jitter) {
    jt = unit_float(hash5(tx, ty, uint32_t(s), p.seed, kDimTime));
    ju = unit_float(hash5(tx, ty, uint32_t(s), p.seed, kDimLensU));
    jv = unit_float(hash5(tx, ty, uint32_t(s), p.seed, kDimLensV));
  }
  r.time = (float(ts) + jt) / float(n);
  const int lx = int(ls % uint32_t(p.strata_x)), ly = int(ls / uint32_t(p.strata_x));
  r.lens_u = (float(lx) + ju) / float(p.strata_x);
  r.lens_v = (float(ly) + jv) / float(p.strata_y);
  // Rounding can reach the top of the range: keep [0, 1).
  const float below_one = 0.99999994f;
  r.time = r.time < below_one ? r.time : below_one;
  r.lens_u = r.lens_u < below_one ? r.lens_u : below_one;
  r.lens_v = r.lens_v < below_one ? r.lens_v : below_one;
  return r;
}

}  // namespace reyes
