// The counter-based hash and the samplers: uniformity (chi-square), stratification, and the
// three time/lens strategies.
#include "reyes/core/sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace reyes {
namespace {

// Upper critical value of chi-square with `dof` degrees of freedom at p = 0.001
// (Wilson-Hilferty approximation; accurate to well under 1% for dof >= 30).
double chi_square_critical_001(int dof) {
  const double z = 3.090232;  // standard normal quantile for 0.999
  double k = dof, a = 2.0 / (9.0 * k);
  return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

double chi_square(const std::vector<int>& bins, double expected) {
  double c = 0;
  for (int b : bins) c += (b - expected) * (b - expected) / expected;
  return c;
}

TEST(Hash, UnitFloatIsUniform) {
  const int kBins = 64, kDraws = 64 * 2000;
  for (uint32_t dim = 0; dim < 5; ++dim) {
    std::vector<int> bins(kBins, 0);
    for (int i = 0; i < kDraws; ++i) {
      float u = unit_float(hash5(uint32_t(i % 300), uint32_t(i / 300), 3, 42, dim));
      ASSERT_GE(u, 0.0f);
      ASSERT_LT(u, 1.0f);
      ++bins[int(u * kBins)];
    }
    EXPECT_LT(chi_square(bins, double(kDraws) / kBins), chi_square_critical_001(kBins - 1))
        << "dimension " << dim;
  }
}

TEST(Hash, ChangesWithEveryInput) {
  uint32_t base = hash5(1, 2, 3, 4, 5);
  EXPECT_NE(base, hash5(2, 2, 3, 4, 5));
  EXPECT_NE(base, hash5(1, 3, 3, 4, 5));
  EXPECT_NE(base, hash5(1, 2, 4, 4, 5));
  EXPECT_NE(base, hash5(1, 2, 3, 5, 5));
  EXPECT_NE(base, hash5(1, 2, 3, 4, 6));
}

TEST(Sampler, PositionsAreStratifiedInsideTheirPixel) {
  SamplerParams p;
  p.strata_x = 4;
  p.strata_y = 3;
  for (int py = 0; py < 8; ++py)
    for (int px = 0; px < 8; ++px)
      for (int s = 0; s < p.spp(); ++s) {
        SampleRecord r = make_sample(p, px, py, s);
        int ox = r.x - px * kSubpixel, oy = r.y - py * kSubpixel;
        ASSERT_GE(ox, 0);
        ASSERT_LT(ox, kSubpixel);
        ASSERT_GE(oy, 0);
        ASSERT_LT(oy, kSubpixel);
        EXPECT_EQ(ox * p.strata_x / kSubpixel, s % p.strata_x);
        EXPECT_EQ(oy * p.strata_y / kSubpixel, s / p.strata_x);
      }
}

TEST(Sampler, JitteredOffsetsAreUniformWithinStrata) {
  SamplerParams p;
  p.strata_x = p.strata_y = 1;
  const int kBins = 32;
  std::vector<int> bins(kBins, 0);
  int n = 0;
  for (int py = 0; py < 100; ++py)
    for (int px = 0; px < 100; ++px, ++n) {
      SampleRecord r = make_sample(p, px, py, 0);
      ++bins[(r.x - px * kSubpixel) * kBins / kSubpixel];
    }
  EXPECT_LT(chi_square(bins, double(n) / kBins), chi_square_critical_001(kBins - 1));
}

TEST(Sampler, WithoutJitterSamplesSitAtStratumCentres) {
  SamplerParams p;
  p.strata_x = p.strata_y = 2;
  p.jitter = false;
  SampleRecord r = make_sample(p, 3, 5, 3);
  EXPECT_EQ(r.x, 3 * kSubpixel + 192);
  EXPECT_EQ(r.y, 5 * kSubpixel + 192);
}

TEST(Sampler, TimeLensStrategies) {
  SamplerParams p;
  p.time_lens = TimeLensStrategy::kCoherent;
  EXPECT_EQ(make_sample(p, 0, 0, 5).time, make_sample(p, 17, 9, 5).time);
  EXPECT_EQ(make_sample(p, 0, 0, 5).lens_u, make_sample(p, 17, 9, 5).lens_u);
  p.time_lens = TimeLensStrategy::kRandom;
  EXPECT_NE(make_sample(p, 0, 0, 5).time, make_sample(p, 17, 9, 5).time);
  p.time_lens = TimeLensStrategy::kRepetitive;
  p.repeat_tile = 4;
  EXPECT_EQ(make_sample(p, 1, 2, 5).time, make_sample(p, 9, 14, 5).time);
  EXPECT_NE(make_sample(p, 1, 2, 5).time, make_sample(p, 2, 2, 5).time);
  // Positions stay per-pixel in every strategy.
  EXPECT_NE(make_sample(p, 1, 2, 5).x - 1 * kSubpixel, make_sample(p, 9, 14, 5).x - 9 * kSubpixel);
}

TEST(Sampler, TimeIsUniform) {
  SamplerParams p;
  const int kBins = 32;
  std::vector<int> bins(kBins, 0);
  int n = 0;
  for (int py = 0; py < 64; ++py)
    for (int px = 0; px < 64; ++px)
      for (int s = 0; s < 4; ++s, ++n) ++bins[int(make_sample(p, px, py, s).time * kBins)];
  EXPECT_LT(chi_square(bins, double(n) / kBins), chi_square_critical_001(kBins - 1));
}

}  // namespace
}  // namespace reyes
