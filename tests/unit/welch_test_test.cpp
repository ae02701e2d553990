// The distributions behind the statistical comparison, and welch_compare on synthetic moment
// images drawn from known normal distributions.
#include "reyes/compare/welch_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

using reyes::Image;
using reyes::WelchOptions;
using reyes::WelchResult;

TEST(Distributions, IncompleteBetaKnownValues) {
  EXPECT_NEAR(reyes::regularized_incomplete_beta(2, 3, 0.5), 0.6875, 1e-12);  // binomial sum
  EXPECT_NEAR(reyes::regularized_incomplete_beta(1, 1, 0.3), 0.3, 1e-12);
  EXPECT_NEAR(reyes::regularized_incomplete_beta(0.5, 0.5, 0.5), 0.5, 1e-12);
  // I_x(a, 1) = x^a; symmetry I_x(a,b) = 1 - I_{1-x}(b,a).
  EXPECT_NEAR(reyes::regularized_incomplete_beta(3.5, 1, 0.7), std::pow(0.7, 3.5), 1e-12);
  EXPECT_NEAR(reyes::regularized_incomplete_beta(5, 2.5, 0.2),
              1 - reyes::regularized_incomplete_beta(2.5, 5, 0.8), 1e-12);
  EXPECT_EQ(reyes::regularized_incomplete_beta(2, 2, 0), 0.0);
  EXPECT_EQ(reyes::regularized_incomplete_beta(2, 2, 1), 1.0);
}

TEST(Distributions, StudentTTwoSided) {
  EXPECT_NEAR(reyes::student_t_two_sided_p(2.0, 10), 0.073388, 2e-6);
  EXPECT_NEAR(reyes::student_t_two_sided_p(-2.0, 10), 0.073388, 2e-6);
  EXPECT_NEAR(reyes::student_t_two_sided_p(2.228139, 10), 0.05, 1e-6);
  EXPECT_NEAR(reyes::student_t_two_sided_p(1.0, 1), 0.5, 1e-12);  // Cauchy
  EXPECT_NEAR(reyes::student_t_two_sided_p(3.0, 1), 1 - 2 / M_PI * std::atan(3.0), 1e-12);
  EXPECT_NEAR(reyes::student_t_two_sided_p(1.959964, 1e7), 0.05, 1e-5);  // normal limit
  EXPECT_EQ(reyes::student_t_two_sided_p(0.0, 7), 1.0);
  EXPECT_EQ(reyes::student_t_two_sided_p(INFINITY, 7), 0.0);
  EXPECT_LT(reyes::student_t_two_sided_p(40.0, 100), 1e-60);
}

TEST(Distributions, GammaChiSquareBinomialSidak) {
  EXPECT_NEAR(reyes::regularized_gamma_p(1, 2.5), 1 - std::exp(-2.5), 1e-12);
  EXPECT_NEAR(reyes::regularized_gamma_q(1, 0.3), std::exp(-0.3), 1e-12);
  EXPECT_NEAR(reyes::regularized_gamma_p(0.5, 2.0), std::erf(std::sqrt(2.0)), 1e-12);
  EXPECT_NEAR(reyes::chi_square_survival(3.841459, 1), 0.05, 1e-6);
  EXPECT_NEAR(reyes::chi_square_survival(30.14353, 19), 0.05, 1e-6);
  EXPECT_NEAR(reyes::chi_square_survival(36.19087, 19), 0.01, 1e-6);
  EXPECT_NEAR(reyes::chi_square_survival(2.0, 2), std::exp(-1.0), 1e-12);
  EXPECT_NEAR(reyes::binomial_upper_tail(8, 10, 0.5), 56.0 / 1024, 1e-12);
  EXPECT_EQ(reyes::binomial_upper_tail(0, 10, 0.5), 1.0);
  EXPECT_NEAR(reyes::sidak_alpha(0.01, 4096), 1 - std::pow(0.99, 1.0 / 4096), 1e-15);
  EXPECT_NEAR(reyes::sidak_p(0.01, 3), 1 - std::pow(0.99, 3), 1e-15);
  EXPECT_EQ(reyes::sidak_alpha(0.01, 1), 0.01);
}

TEST(Distributions, WelchT) {
  reyes::WelchT w = reyes::welch_t_test(1.0, 1.0, 10, 0.0, 1.0, 10);
  EXPECT_NEAR(w.t, std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(w.df, 18.0, 1e-12);
  EXPECT_NEAR(w.p, 0.038222, 5e-5);
  // Unequal variances and counts: df by Welch-Satterthwaite.
  w = reyes::welch_t_test(0.0, 4.0, 5, 1.0, 1.0, 20);
  double sa = 4.0 / 5, sb = 1.0 / 20;
  EXPECT_NEAR(w.df, (sa + sb) * (sa + sb) / (sa * sa / 4 + sb * sb / 19), 1e-12);
  EXPECT_NEAR(w.t, -1.0 / std::sqrt(sa + sb), 1e-12);
  // Both variances zero.
  EXPECT_EQ(reyes::welch_t_test(0.5, 0, 8, 0.5, 0, 8).p, 1.0);
  EXPECT_EQ(reyes::welch_t_test(0.5, 0, 8, 0.6, 0, 8).p, 0.0);
}

namespace {

// A w x h image whose moment channels hold n samples per pixel from N(mean, sd) per channel.
Image moment_image(int w, int h, int n, double mean, double sd, unsigned seed) {
  Image im(w, h, {"R", "G", "B", "A"});
  reyes::add_moment_channels(im);
  reyes::MomentLayout l = reyes::MomentLayout::find(im);
  EXPECT_TRUE(l.complete());
  std::mt19937 rng(seed);
  std::normal_distribution<double> dist(mean, sd);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Accumulate in double (as a renderer should), store as float.
      double s[3] = {0, 0, 0}, q[3] = {0, 0, 0};
      for (int i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
          double v = dist(rng);
          s[c] += v;
          q[c] += v * v;
        }
      for (int c = 0; c < 3; ++c) {
        im.at(x, y, l.sum[size_t(c)]) = float(s[c]);
        im.at(x, y, l.sumsq[size_t(c)]) = float(q[c]);
        im.at(x, y, c) = float(s[c] / n);
      }
      im.at(x, y, l.count) = float(n);
    }
  return im;
}

}  // namespace

TEST(WelchCompare, SameDistributionPassesWithUniformPValues) {
  Image a = moment_image(64, 64, 64, 0.5, 0.05, 1);
  Image b = moment_image(64, 64, 64, 0.5, 0.05, 2);
  WelchResult r = reyes::welch_compare(a, b);
  EXPECT_EQ(r.verdict, reyes::DiffVerdict::kPass) << reyes::format_welch_summary(r);
  EXPECT_EQ(r.tested_pixels, 64 * 64);
  EXPECT_EQ(r.failing_pixels, 0);
  EXPECT_DOUBLE_EQ(r.pass_fraction, 1.0);
  EXPECT_NEAR(r.alpha_per_test, 1 - std::pow(0.99, 1.0 / 4096), 1e-15);
  ASSERT_EQ(r.histogram.size(), 20u);
  double expected = 4096.0 / 20;
  for (int64_t h : r.histogram) {
    EXPECT_GT(double(h), expected * 0.7);
    EXPECT_LT(double(h), expected * 1.3);
  }
  EXPECT_GT(r.uniformity_p, 0.001) << "chi2 " << r.chi_square;
  EXPECT_GT(r.small_p_excess_p, 0.01);
  for (double s : r.mean_shift) EXPECT_LT(std::fabs(s), 1e-3);
}

TEST(WelchCompare, OnePercentBiasIsFlagged) {
  Image a = moment_image(64, 64, 64, 0.505, 0.05, 3);
  Image b = moment_image(64, 64, 64, 0.5, 0.05, 2);
  WelchResult r = reyes::welch_compare(a, b);
  EXPECT_EQ(r.verdict, reyes::DiffVerdict::kFail) << reyes::format_welch_summary(r);
  EXPECT_LT(r.small_p_excess_p, 1e-6);
  EXPECT_LT(r.uniformity_p, 1e-6);
  EXPECT_GT(r.small_p_count, int64_t(1.5 * r.small_p_expected));
  for (double s : r.mean_shift) EXPECT_NEAR(s, 0.005, 1e-3);
  nlohmann::json j = r;
  EXPECT_EQ(j["verdict"], "fail");
  EXPECT_EQ(j["histogram"].size(), 20u);
}

TEST(WelchCompare, LocalDifferenceFailsThatPixel) {
  Image a = moment_image(32, 32, 64, 0.5, 0.05, 4);
  Image b = moment_image(32, 32, 64, 0.5, 0.05, 5);
  reyes::MomentLayout l = reyes::MomentLayout::find(a);
  // Pixel (9, 20): G shifted by +0.1 (two standard deviations of a sample).
  float n = a.at(9, 20, l.count);
  float s = a.at(9, 20, l.sum[1]);
  a.at(9, 20, l.sumsq[1]) += 2 * 0.1f * s + n * 0.01f;
  a.at(9, 20, l.sum[1]) += n * 0.1f;
  WelchResult r = reyes::welch_compare(a, b);
  EXPECT_EQ(r.verdict, reyes::DiffVerdict::kFail);
  EXPECT_EQ(r.failing_pixels, 1);
  ASSERT_FALSE(r.worst.empty());
  EXPECT_EQ(r.worst[0].x, 9);
  EXPECT_EQ(r.worst[0].y, 20);
  EXPECT_EQ(r.worst[0].channel, "G");
  EXPECT_LT(r.worst[0].p, r.alpha_per_test);
}

TEST(WelchCompare, ConstantPixelsAndGreyChannels) {
  // All samples zero in both (background): not tested, pass.
  Image a = moment_image(8, 8, 16, 0.0, 0.0, 6), b = a;
  WelchResult r = reyes::welch_compare(a, b);
  EXPECT_EQ(r.verdict, reyes::DiffVerdict::kPass);
  EXPECT_EQ(r.constant_pixels, 64);
  EXPECT_EQ(r.tested_pixels, 0);
  // Constant but different values: fails.
  Image c = moment_image(8, 8, 16, 0.25, 0.0, 6);
  Image d = moment_image(8, 8, 16, 0.5, 0.0, 6);
  r = reyes::welch_compare(c, d);
  EXPECT_EQ(r.verdict, reyes::DiffVerdict::kFail);
  EXPECT_EQ(r.failing_pixels, 64);
  // Equal non-zero constants: pass.
  EXPECT_EQ(reyes::welch_compare(d, d).constant_pixels, 64);

  // Grey pixels (R = G = B): one test per pixel, not three, so p is not inflated.
  Image g1 = moment_image(4, 4, 32, 0.5, 0.05, 7), g2 = moment_image(4, 4, 32, 0.5, 0.05, 8);
  for (Image* im : {&g1, &g2}) {
    reyes::MomentLayout l = reyes::MomentLayout::find(*im);
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x)
        for (int k = 1; k < 3; ++k) {
          im->at(x, y, l.sum[size_t(k)]) = im->at(x, y, l.sum[0]);
          im->at(x, y, l.sumsq[size_t(k)]) = im->at(x, y, l.sumsq[0]);
        }
  }
  WelchOptions only_r;
  only_r.channels = {"R"};
  WelchResult grey = reyes::welch_compare(g1, g2), red = reyes::welch_compare(g1, g2, only_r);
  EXPECT_EQ(grey.histogram, red.histogram);
  EXPECT_DOUBLE_EQ(grey.min_p, red.min_p);
}

TEST(WelchCompare, MissingMomentsAndSizeMismatch) {
  Image plain(4, 4, {"R", "G", "B", "A"});
  Image m = moment_image(4, 4, 8, 0.5, 0.1, 9);
  WelchResult r = reyes::welch_compare(plain, m);
  EXPECT_EQ(r.verdict, reyes::DiffVerdict::kMismatch);
  EXPECT_NE(r.mismatch.find("R.sum"), std::string::npos) << r.mismatch;
  EXPECT_EQ(reyes::welch_compare(m, moment_image(4, 5, 8, 0.5, 0.1, 9)).verdict,
            reyes::DiffVerdict::kMismatch);
}

TEST(WelchCompare, SampleMomentHelpers) {
  Image im(2, 1, {"R", "G", "B"});
  im.at(1, 0, 2) = 0.75f;
  reyes::add_sample_moments(im, 0, 0, 1.0f, 2.0f, 3.0f);
  reyes::add_sample_moments(im, 0, 0, 3.0f, 2.0f, 1.0f);
  EXPECT_EQ(im.channel_count(), 3 + 7);
  EXPECT_EQ(im.at(1, 0, 2), 0.75f) << "existing data kept";
  EXPECT_EQ(im.at(0, 0, im.channel_index("R.sum")), 4.0f);
  EXPECT_EQ(im.at(0, 0, im.channel_index("R.sumsq")), 10.0f);
  EXPECT_EQ(im.at(0, 0, im.channel_index("G.sumsq")), 8.0f);
  EXPECT_EQ(im.at(0, 0, im.channel_index("count")), 2.0f);
  EXPECT_EQ(im.at(1, 0, im.channel_index("count")), 0.0f);
  EXPECT_EQ(reyes::moment_channel_names(),
            (std::vector<std::string>{"R.sum", "R.sumsq", "G.sum", "G.sumsq", "B.sum", "B.sumsq",
                                      "count"}));
}
