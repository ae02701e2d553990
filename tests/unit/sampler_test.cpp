// The counter-based hash and the samplers: uniformity (chi-square), stratification, and the
// three time/lens strategies.
#include "reyes/core/sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "reyes/cpu/cpu_renderer.h"
#include "reyes/scene/rib_parser.h"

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

// Non-square strata (PixelSamples x != y): sample s of every pixel lies in stratum
// (s % x, s / x), and within its stratum it is uniform and its x and y are independent.
struct Strata {
  int x, y;
};

class NonSquareStrata : public ::testing::TestWithParam<Strata> {};

// Probability that a jitter uniform in [0, 1) puts the sample of stratum k (of n) at
// fixed-point unit u: the length of [u, u + 1) * n / 256 inside [k, k + 1).
double unit_probability(int u, int k, int n) {
  const double lo = double(u) * n / kSubpixel, hi = double(u + 1) * n / kSubpixel;
  return std::max(0.0, std::min(hi, double(k + 1)) - std::max(lo, double(k)));
}

// Which of `bins` equal parts of its stratum the unit u falls in (by the unit's middle).
int stratum_bin(int u, int k, int n, int bins) {
  const double r = (u + 0.5) * n / kSubpixel - k;
  return std::min(bins - 1, std::max(0, int(r * bins)));
}

TEST_P(NonSquareStrata, EverySampleInItsOwnStratumUniformWithin) {
  const Strata st = GetParam();
  SamplerParams p;
  p.strata_x = st.x;
  p.strata_y = st.y;
  const int kBins = 4, kPixels = 96;
  // Joint histogram of (x bin, y bin) within the stratum, pooled over strata, and the exact
  // expected probability of each cell (a product: x and y jitters are independent).
  std::vector<int> observed(kBins * kBins, 0);
  std::vector<double> expected(kBins * kBins, 0.0);
  for (int s = 0; s < p.spp(); ++s) {
    const int kx = s % st.x, ky = s / st.x;
    std::vector<double> px(kBins, 0.0), py(kBins, 0.0);
    for (int u = 0; u < kSubpixel; ++u) {
      px[size_t(stratum_bin(u, kx, st.x, kBins))] += unit_probability(u, kx, st.x);
      py[size_t(stratum_bin(u, ky, st.y, kBins))] += unit_probability(u, ky, st.y);
    }
    for (int by = 0; by < kBins; ++by)
      for (int bx = 0; bx < kBins; ++bx)
        expected[size_t(by * kBins + bx)] += px[size_t(bx)] * py[size_t(by)];
  }
  int n = 0;
  for (int py = 0; py < kPixels; ++py)
    for (int px = 0; px < kPixels; ++px)
      for (int s = 0; s < p.spp(); ++s, ++n) {
        const SampleRecord r = make_sample(p, px, py, s);
        const int ox = r.x - px * kSubpixel, oy = r.y - py * kSubpixel;
        ASSERT_GE(ox, 0);
        ASSERT_LT(ox, kSubpixel);
        ASSERT_GE(oy, 0);
        ASSERT_LT(oy, kSubpixel);
        const int kx = s % st.x, ky = s / st.x;
        ASSERT_EQ(ox * st.x / kSubpixel, kx) << "sample " << s << " of pixel " << px << "," << py;
        ASSERT_EQ(oy * st.y / kSubpixel, ky) << "sample " << s << " of pixel " << px << "," << py;
        ++observed[size_t(stratum_bin(oy, ky, st.y, kBins) * kBins +
                          stratum_bin(ox, kx, st.x, kBins))];
      }
  double chi = 0;
  for (size_t b = 0; b < observed.size(); ++b) {
    const double e = expected[b] / p.spp() * n;
    ASSERT_GT(e, 5.0);
    chi += (observed[b] - e) * (observed[b] - e) / e;
  }
  EXPECT_LT(chi, chi_square_critical_001(kBins * kBins - 1));
}

INSTANTIATE_TEST_SUITE_P(Sampler, NonSquareStrata,
                         ::testing::Values(Strata{2, 8}, Strata{8, 2}, Strata{3, 5}, Strata{5, 3},
                                           Strata{1, 16}, Strata{16, 1}),
                         [](const ::testing::TestParamInfo<Strata>& info) {
                           return std::to_string(info.param.x) + "x" + std::to_string(info.param.y);
                         });

// Through the whole renderer: PixelSamples 2 8 and a rectangle whose edges lie on stratum
// boundaries (x = 10.5 px, half a pixel; y = 4.125 px, one eighth) covers an exact number of
// each pixel's 16 samples whatever the jitter: 8 in column 10, 14 in row 4, 7 at their corner.
// A 1x1 box filter makes alpha = covered / 16 exactly.
TEST(Sampler, PixelSamplesTwoByEightCoverAStrataAlignedRectangleExactly) {
  const std::string rib =
      "Format 32 16 1\nPixelSamples 2 8\nPixelFilter \"box\" 1 1\n"
      "Projection \"orthographic\"\nScreenWindow 0 32 0 16\nWorldBegin\nSurface \"constant\"\n"
      // camera y = 16 - raster y: raster rows [4.125, 12.125) are camera y (3.875, 11.875]
      "Patch \"bilinear\" \"P\" [10.5 11.875 5  20.5 11.875 5  10.5 3.875 5  20.5 3.875 5]\n"
      "WorldEnd\n";
  const Scene scene = parse_rib_string(rib, "strata.rib");
  ASSERT_EQ(scene.options.pixel_samples_x, 2);
  ASSERT_EQ(scene.options.pixel_samples_y, 8);
  for (uint32_t seed : {0u, 1u, 2u}) {
    RenderSettings settings;
    settings.seed = seed;
    const FrameOutput out = render_cpu(scene, settings);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 32; ++x) {
        const int cols = x == 10 ? 1 : (x > 10 && x < 20) ? 2 : (x == 20 ? 1 : 0);  // of 2
        const int rows = y == 4 ? 7 : (y > 4 && y < 12) ? 8 : (y == 12 ? 1 : 0);    // of 8
        ASSERT_EQ(out.image.at(x, y, 3) * 16, float(cols * rows))
            << "pixel " << x << "," << y << " seed " << seed;
      }
  }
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
