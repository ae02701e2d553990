// The sweep's error metrics against values known in closed form: identical images, an image
// shifted by one pixel, added noise of known variance, SSIM of constant images, and the split
// into silhouette band and interior.
#include "reyes/compare/sweep_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "reyes/compare/ssim.h"

using reyes::Image;
using reyes::point_error;
using reyes::PointError;
using reyes::silhouette_band;

namespace {

// R G B A Z with every colour channel `v`, alpha 1, depth 1.
Image constant_image(int w, int h, float v) {
  Image im(w, h, {"R", "G", "B", "A", "Z"});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) im.at(x, y, c) = v;
      im.at(x, y, 3) = 1;
      im.at(x, y, 4) = 1;
    }
  return im;
}

std::vector<uint8_t> no_band(const Image& im) {
  return std::vector<uint8_t>(size_t(im.width) * size_t(im.height), 0);
}

TEST(SweepError, IdenticalImages) {
  Image a = constant_image(32, 24, 0.4f);
  for (int x = 0; x < 32; ++x) a.at(x, 5, 0) = float(x) / 32;  // some structure
  const PointError e = point_error(a, a, no_band(a));
  EXPECT_EQ(e.rmse, 0);
  EXPECT_EQ(e.mean_abs_error, 0);
  EXPECT_TRUE(std::isinf(e.psnr) && e.psnr > 0);
  EXPECT_DOUBLE_EQ(e.ssim, 1.0);
  EXPECT_EQ(e.see_through_pixels, 0);
}

// Columns alternate 0.25 / 0.75; shifted one pixel every value is off by exactly 0.5 (the
// pattern is periodic, so there is no border effect): RMSE = MAE = 0.5, PSNR = 20 log10(1/0.5).
TEST(SweepError, ImageShiftedByOnePixel) {
  Image a = constant_image(40, 30, 0), b = constant_image(40, 30, 0);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x)
      for (int c = 0; c < 3; ++c) {
        a.at(x, y, c) = x % 2 ? 0.75f : 0.25f;
        b.at(x, y, c) = (x + 1) % 2 ? 0.75f : 0.25f;
      }
  const PointError e = point_error(b, a, no_band(a));
  EXPECT_NEAR(e.rmse, 0.5, 1e-12);
  EXPECT_NEAR(e.mean_abs_error, 0.5, 1e-12);
  EXPECT_NEAR(e.psnr, 20 * std::log10(2.0), 1e-9);  // 6.0206 dB
  EXPECT_LT(e.ssim, 0.0);                           // anti-correlated structure: SSIM is negative
}

// Gaussian noise of standard deviation 0.05 on a mid-grey image (no clamping at 0 or 1):
// RMSE -> 0.05 and PSNR -> 20 log10(1 / 0.05) = 26.02 dB. With N = 3 x 256 x 256 values the
// RMSE's relative standard error is 1/sqrt(2N) = 0.16%, so 1% is five standard errors.
TEST(SweepError, AddedNoiseOfKnownVariance) {
  const double sigma = 0.05;
  Image ref = constant_image(256, 256, 0.5f), noisy = ref;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, sigma);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x)
      for (int c = 0; c < 3; ++c) noisy.at(x, y, c) = float(0.5 + noise(rng));
  const PointError e = point_error(noisy, ref, no_band(ref));
  EXPECT_NEAR(e.rmse, sigma, 0.01 * sigma);
  EXPECT_NEAR(e.psnr, 20 * std::log10(1 / sigma), 0.1);
  EXPECT_NEAR(e.mean_abs_error, sigma * std::sqrt(2 / M_PI), 0.01 * sigma);  // E|X| of a normal
  // SSIM of constant + noise against the constant: the reference has no variance and the
  // covariance is ~0, so each window gives C2 / (v + C2), v the window's weighted variance
  // (~ sigma^2 (1 - sum w^2), sum w^2 = 0.035 for the 11x11, 1.5 px Gaussian): 0.27 at the
  // mean variance; the mean of the ratio is a little higher (Jensen), well inside 0.25..0.32.
  EXPECT_GT(e.ssim, 0.25);
  EXPECT_LT(e.ssim, 0.32);
}

// Constant images have zero variance in every window: SSIM is exactly the luminance term
// (2 mu1 mu2 + C1) / (mu1^2 + mu2^2 + C1), C1 = (0.01 L)^2.
TEST(SweepError, SsimOfConstantImagesIsTheLuminanceTerm) {
  const Image a = constant_image(20, 20, 0.3f), b = constant_image(20, 20, 0.5f);
  const double m1 = double(0.3f), m2 = double(0.5f), c1 = 1e-4;
  const double expected = (2 * m1 * m2 + c1) / (m1 * m1 + m2 * m2 + c1);
  EXPECT_NEAR(reyes::ssim(a, b, {"R", "G", "B"}), expected, 1e-9);
  EXPECT_NEAR(reyes::ssim(b, a, {"R", "G", "B"}), expected, 1e-9);  // symmetric
  // Smaller than the window: the window shrinks to the image (odd side), same closed form.
  EXPECT_NEAR(reyes::ssim(constant_image(4, 6, 0.3f), constant_image(4, 6, 0.5f), {"R"}), expected,
              1e-9);
  EXPECT_THROW(reyes::ssim(a, constant_image(21, 20, 0.5f), {"R"}), std::invalid_argument);
}

// A covered square on an empty background: the band follows its edge, and an error placed
// only in the middle of the square counts as interior error, one on the edge as band error.
TEST(SweepError, SilhouetteBandAndInteriorSplit) {
  Image ref(32, 32, {"R", "G", "B", "A", "Z"});
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) ref.at(x, y, 4) = 3.4e38f;
  for (int y = 8; y < 24; ++y)
    for (int x = 8; x < 24; ++x) {
      for (int c = 0; c < 4; ++c) ref.at(x, y, c) = 1;
      ref.at(x, y, 4) = 5;
    }
  const std::vector<uint8_t> band = silhouette_band(ref, 1);
  const auto in_band = [&](int x, int y) { return band[size_t(y) * 32 + size_t(x)] != 0; };
  EXPECT_TRUE(in_band(8, 16) && in_band(7, 16) && in_band(6, 16));  // radius 1 around the edge
  EXPECT_FALSE(in_band(5, 16));
  EXPECT_FALSE(in_band(16, 16));
  EXPECT_FALSE(in_band(0, 0));

  Image interior_err = ref;
  interior_err.at(16, 16, 0) = 0;  // 1 -> 0 in R of one interior pixel
  PointError e = point_error(interior_err, ref, band);
  EXPECT_EQ(e.rmse_band, 0);
  EXPECT_GT(e.rmse_interior, 0);
  EXPECT_EQ(e.band_pixels + e.interior_pixels, 32 * 32);

  Image edge_err = ref;
  edge_err.at(8, 16, 1) = 0;
  e = point_error(edge_err, ref, band);
  EXPECT_EQ(e.rmse_interior, 0);
  EXPECT_GT(e.rmse_band, 0);
  // Per-region RMSE over the region's values: one error of 1 among band_pixels * 3 values.
  EXPECT_NEAR(e.rmse_band, std::sqrt(1.0 / (3.0 * double(e.band_pixels))), 1e-12);

  // A depth step inside the covered region (one surface in front of another) is a silhouette.
  Image stepped = ref;
  for (int y = 8; y < 24; ++y)
    for (int x = 16; x < 24; ++x) stepped.at(x, y, 4) = 9;
  EXPECT_TRUE(silhouette_band(stepped, 0)[16 * 32 + 16]);
  EXPECT_FALSE(silhouette_band(ref, 0)[16 * 32 + 16]);
}

TEST(SweepError, SeeThroughPixelsCountHoles) {
  const Image ref = constant_image(16, 16, 0.5f);
  Image holed = ref;
  holed.at(3, 3, 3) = 0.2f;   // see-through by 0.8
  holed.at(9, 9, 3) = 0.95f;  // a little low, within 0.1: not a hole
  EXPECT_EQ(point_error(holed, ref, no_band(ref)).see_through_pixels, 1);
}

// The error's structure in closed form. White noise: every lag's autocorrelation is 0 (its
// standard error over 2 x 256 x 256 pairs is 0.003, so 0.02 is seven of them). A random 4 x 4
// tile repeated over the image (what a repetitive sampler's error looks like): exactly 1 at lag
// 4, its first peak. A smooth error (a sine of period 64 px along x, constant along y): near 1
// at lag 1, (1 + cos(2 pi / 64)) / 2 = 0.9976 in the limit.
TEST(SweepError, ErrorStructureWhiteTiledAndSmooth) {
  const int n = 256;
  const Image ref = constant_image(n, n, 0.5f);
  Image white = ref, tiled = ref, smooth = ref;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 0.05);
  double tile[4][4];
  for (auto& row : tile)
    for (double& v : row) v = noise(rng);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const double w = noise(rng);
      for (int c = 0; c < 3; ++c) {
        white.at(x, y, c) = float(0.5 + w);
        tiled.at(x, y, c) = float(0.5 + tile[y % 4][x % 4]);
        smooth.at(x, y, c) = float(0.5 + 0.05 * std::sin(2 * M_PI * x / 64.0));
      }
    }
  const PointError w = point_error(white, ref, no_band(ref));
  EXPECT_LT(std::fabs(w.error_corr_lag1), 0.02);
  EXPECT_LT(w.error_corr_peak, 0.02);
  const PointError t = point_error(tiled, ref, no_band(ref));
  EXPECT_EQ(t.error_corr_peak_lag, 4);
  EXPECT_NEAR(t.error_corr_peak, 1.0, 1e-6);
  const PointError s = point_error(smooth, ref, no_band(ref));
  EXPECT_NEAR(s.error_corr_lag1, (1 + std::cos(2 * M_PI / 64)) / 2, 0.01);
  EXPECT_EQ(reyes::error_autocorrelation(ref, ref, 1), 0.0);  // no error at all
}

}  // namespace
