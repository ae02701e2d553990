// Per-pixel statistical comparison of two renders whose sample patterns differ (tier T4 of
// docs/architecture.md): Welch's unequal-variance t-test per pixel and channel, from per-pixel
// sample moments, with Sidak correction, plus the p-value histogram and its uniformity.
// See docs/image-metrics.md.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "reyes/compare/image_metrics.h"  // DiffVerdict
#include "reyes/frame/image.h"

namespace reyes {

// ---- Moment channels (written by `reyes render --moments`) ---------------------------------
// For each colour channel C: "C.sum" (sum of the pixel's raw sample values) and "C.sumsq" (sum
// of their squares), and one shared "count" (number of samples in the pixel). The samples are
// the unweighted, unfiltered values of the samples inside the pixel.

inline const std::vector<std::string>& default_moment_colours() {
  static const std::vector<std::string> kRGB = {"R", "G", "B"};
  return kRGB;
}
inline std::string moment_sum_name(const std::string& c) {
  return c + ".sum";
}
inline std::string moment_sumsq_name(const std::string& c) {
  return c + ".sumsq";
}
constexpr const char* kMomentCountName = "count";

// "R.sum", "R.sumsq", "G.sum", ..., "count".
std::vector<std::string> moment_channel_names(
    const std::vector<std::string>& colours = default_moment_colours());

// Where the moment channels of `colours` are in `image` (-1 where absent).
struct MomentLayout {
  int count = -1;
  std::vector<int> sum, sumsq;  // one per colour
  static MomentLayout find(const Image& image,
                           const std::vector<std::string>& colours = default_moment_colours());
  bool complete() const;
};

// Appends the moment channels that `image` lacks, zero-filled; existing data is kept.
void add_moment_channels(Image& image,
                         const std::vector<std::string>& colours = default_moment_colours());

// Accumulates one sample into pixel (x, y): values[i] is the sample's value of colours[i].
// The layout must be complete (use add_moment_channels first).
void add_sample_moments(Image& image, const MomentLayout& layout, int x, int y,
                        const float* values);
// Convenience for R G B (looks the channels up; adds them when missing).
void add_sample_moments(Image& image, int x, int y, float r, float g, float b);

// ---- Distributions ---------------------------------------------------------------------------

// I_x(a, b), a, b > 0, x in [0, 1] (continued fraction, modified Lentz).
double regularized_incomplete_beta(double a, double b, double x);
// P(s, x) and Q(s, x) = 1 - P(s, x), s > 0, x >= 0 (series / continued fraction).
double regularized_gamma_p(double s, double x);
double regularized_gamma_q(double s, double x);
// Two-sided p-value of Student's t with df degrees of freedom: P(|T| >= |t|).
double student_t_two_sided_p(double t, double df);
// P(X >= x) for X chi-square with dof degrees of freedom.
double chi_square_survival(double x, double dof);
// P(X >= k) for X ~ Binomial(n, q).
double binomial_upper_tail(int64_t k, int64_t n, double q);
// Sidak: the per-test level giving family-wise level alpha over n tests, 1 - (1-alpha)^(1/n);
// and the family-wise p of the smallest of n p-values, 1 - (1-p)^n.
double sidak_alpha(double alpha, double n);
double sidak_p(double p, double n);

struct WelchT {
  double t = 0, df = 0, p = 1;
};
// Welch's t-test of two means from (mean, unbiased variance, sample count). When both variances
// are zero: p = 1 if the means are equal, else 0 (t = +-inf, df = 0).
WelchT welch_t_test(double mean_a, double var_a, double n_a, double mean_b, double var_b,
                    double n_b);

// ---- The image comparison --------------------------------------------------------------------

struct WelchOptions {
  double alpha = 0.01;  // family-wise level over all tested pixels (Sidak)
  std::vector<std::string> channels = default_moment_colours();
  int histogram_bins = 20;
  // Also fail when the p-value histogram has a significant excess of small p-values (its first
  // bin, binomial test at level alpha): catches a small bias spread over many pixels that no
  // single pixel shows (e.g. a 1% brightness shift).
  bool check_small_p_excess = true;
  int worst_pixels = 10;  // how many of the smallest-p pixels to list
};

struct WelchPixel {
  int x = 0, y = 0;
  double p = 1;         // the pixel's Sidak-corrected p over its channels
  std::string channel;  // the channel with the smallest p
  double mean_a = 0, mean_b = 0, t = 0, df = 0;
};

struct WelchResult {
  DiffVerdict verdict = DiffVerdict::kPass;  // pass | fail | mismatch (missing channels, sizes)
  std::string mismatch;
  std::vector<std::string> reasons;
  WelchOptions options;

  int width = 0, height = 0;
  int64_t pixels = 0;           // width * height
  int64_t tested_pixels = 0;    // N of the Sidak correction
  int64_t constant_pixels = 0;  // both images constant and equal there: not tested, pass
  int64_t skipped_pixels = 0;   // fewer than 2 samples in an image: not tested
  double alpha = 0.01, alpha_per_test = 0;
  int64_t failing_pixels = 0;  // tested pixels with p < alpha_per_test
  double pass_fraction = 1;    // (tested - failing) / tested
  double min_p = 1;
  std::vector<WelchPixel> worst;   // smallest p first
  std::vector<double> mean_shift;  // per channel: mean over tested pixels of mean_a - mean_b

  std::vector<int64_t> histogram;  // of the tested pixels' p, bins over [0, 1]
  double chi_square = 0, chi_square_dof = 0, uniformity_p = 1;  // histogram vs uniform
  int64_t small_p_count = 0;                                    // p in the first bin
  double small_p_expected = 0;
  double small_p_excess_p = 1;  // binomial P(X >= small_p_count) under the null

  int exit_status() const { return int(verdict); }
};

// `a` and `b` must carry the moment channels of options.channels.
WelchResult welch_compare(const Image& a, const Image& b, const WelchOptions& options = {});

std::string format_welch_summary(const WelchResult& r, const std::string& a_name = "A",
                                 const std::string& b_name = "B");
void to_json(nlohmann::json& j, const WelchResult& r);

}  // namespace reyes
