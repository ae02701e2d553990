#include "reyes/compare/welch_test.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace reyes {

// ---- Moment channels ---------------------------------------------------------------------------

std::vector<std::string> moment_channel_names(const std::vector<std::string>& colours) {
  std::vector<std::string> names;
  for (const auto& c : colours) {
    names.push_back(moment_sum_name(c));
    names.push_back(moment_sumsq_name(c));
  }
  names.push_back(kMomentCountName);
  return names;
}

MomentLayout MomentLayout::find(const Image& image, const std::vector<std::string>& colours) {
  MomentLayout m;
  m.count = image.channel_index(kMomentCountName);
  for (const auto& c : colours) {
    m.sum.push_back(image.channel_index(moment_sum_name(c)));
    m.sumsq.push_back(image.channel_index(moment_sumsq_name(c)));
  }
  return m;
}

bool MomentLayout::complete() const {
  if (count < 0) return false;
  for (int i : sum)
    if (i < 0) return false;
  for (int i : sumsq)
    if (i < 0) return false;
  return true;
}

void add_moment_channels(Image& image, const std::vector<std::string>& colours) {
  std::vector<std::string> add;
  for (const auto& n : moment_channel_names(colours))
    if (image.channel_index(n) < 0) add.push_back(n);
  if (add.empty()) return;
  const size_t old_nc = image.channels.size();
  const size_t new_nc = old_nc + add.size();
  const size_t npix = size_t(image.width) * size_t(image.height);
  std::vector<float> data(npix * new_nc, 0.0f);
  for (size_t i = 0; i < npix && old_nc > 0; ++i)
    std::copy(image.data.begin() + std::ptrdiff_t(i * old_nc),
              image.data.begin() + std::ptrdiff_t((i + 1) * old_nc),
              data.begin() + std::ptrdiff_t(i * new_nc));
  image.channels.insert(image.channels.end(), add.begin(), add.end());
  image.data = std::move(data);
}

void add_sample_moments(Image& image, const MomentLayout& layout, int x, int y,
                        const float* values) {
  for (size_t k = 0; k < layout.sum.size(); ++k) {
    float v = values[k];
    image.at(x, y, layout.sum[k]) += v;
    image.at(x, y, layout.sumsq[k]) += v * v;
  }
  image.at(x, y, layout.count) += 1.0f;
}

void add_sample_moments(Image& image, int x, int y, float r, float g, float b) {
  MomentLayout layout = MomentLayout::find(image);
  if (!layout.complete()) {
    add_moment_channels(image);
    layout = MomentLayout::find(image);
  }
  const float v[3] = {r, g, b};
  add_sample_moments(image, layout, x, y, v);
}

// ---- Distributions -----------------------------------------------------------------------------

namespace {

constexpr double kTiny = 1e-300;
constexpr double kEps = 1e-15;
constexpr int kMaxIter = 10000;

// Continued fraction for I_x(a, b) (Numerical Recipes' betacf, modified Lentz).
double beta_cf(double a, double b, double x) {
  double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= kMaxIter; ++m) {
    int m2 = 2 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEps) break;
  }
  return h;
}

}  // namespace

double regularized_incomplete_beta(double a, double b, double x) {
  if (!(a > 0) || !(b > 0) || std::isnan(x)) return std::numeric_limits<double>::quiet_NaN();
  if (x <= 0) return 0.0;
  if (x >= 1) return 1.0;
  double ln_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  double front = std::exp(ln_front);
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_cf(a, b, x) / a;
  return 1.0 - front * beta_cf(b, a, 1.0 - x) / b;
}

double regularized_gamma_p(double s, double x) {
  if (!(s > 0) || std::isnan(x) || x < 0) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0) return 0.0;
  if (std::isinf(x)) return 1.0;
  double ln_front = -x + s * std::log(x) - std::lgamma(s);
  if (x < s + 1.0) {
    double ap = s, sum = 1.0 / s, del = sum;
    for (int n = 0; n < kMaxIter; ++n) {
      ap += 1.0;
      del *= x / ap;
      sum += del;
      if (std::fabs(del) < std::fabs(sum) * kEps) break;
    }
    return std::min(1.0, sum * std::exp(ln_front));
  }
  return 1.0 - regularized_gamma_q(s, x);
}

double regularized_gamma_q(double s, double x) {
  if (!(s > 0) || std::isnan(x) || x < 0) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0) return 1.0;
  if (std::isinf(x)) return 0.0;
  if (x < s + 1.0) return 1.0 - regularized_gamma_p(s, x);
  // Continued fraction (Numerical Recipes' gcf, modified Lentz).
  double ln_front = -x + s * std::log(x) - std::lgamma(s);
  double b = x + 1.0 - s, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i <= kMaxIter; ++i) {
    double an = -i * (i - s);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEps) break;
  }
  return std::max(0.0, std::exp(ln_front) * h);
}

double student_t_two_sided_p(double t, double df) {
  if (std::isnan(t) || !(df > 0)) return std::numeric_limits<double>::quiet_NaN();
  if (std::isinf(t)) return 0.0;
  if (std::isinf(df)) return std::erfc(std::fabs(t) / std::sqrt(2.0));  // the normal limit
  double x = df / (df + t * t);
  return std::clamp(regularized_incomplete_beta(0.5 * df, 0.5, x), 0.0, 1.0);
}

double chi_square_survival(double x, double dof) {
  if (x <= 0) return 1.0;
  return regularized_gamma_q(0.5 * dof, 0.5 * x);
}

double binomial_upper_tail(int64_t k, int64_t n, double q) {
  if (k <= 0) return 1.0;
  if (k > n) return 0.0;
  if (q <= 0) return 0.0;
  if (q >= 1) return 1.0;
  // P(X >= k) = I_q(k, n - k + 1).
  return std::clamp(regularized_incomplete_beta(double(k), double(n - k + 1), q), 0.0, 1.0);
}

double sidak_alpha(double alpha, double n) {
  if (n <= 1) return alpha;
  return -std::expm1(std::log1p(-alpha) / n);
}

double sidak_p(double p, double n) {
  if (n <= 1 || p <= 0) return std::max(p, 0.0);
  if (p >= 1) return 1.0;
  return -std::expm1(n * std::log1p(-p));
}

WelchT welch_t_test(double mean_a, double var_a, double n_a, double mean_b, double var_b,
                    double n_b) {
  WelchT r;
  double sa = var_a / n_a, sb = var_b / n_b;
  double se2 = sa + sb;
  double diff = mean_a - mean_b;
  if (!(se2 > 0)) {
    r.df = 0;
    if (diff == 0) {
      r.t = 0;
      r.p = 1;
    } else {
      r.t = diff > 0 ? std::numeric_limits<double>::infinity()
                     : -std::numeric_limits<double>::infinity();
      r.p = 0;
    }
    return r;
  }
  r.t = diff / std::sqrt(se2);
  double den = 0;
  if (sa > 0) den += sa * sa / (n_a - 1.0);
  if (sb > 0) den += sb * sb / (n_b - 1.0);
  r.df = se2 * se2 / den;
  r.p = student_t_two_sided_p(r.t, r.df);
  return r;
}

// ---- The image comparison ----------------------------------------------------------------------

namespace {

struct Moments {
  double n = 0, mean = 0, var = 0, sum = 0, sumsq = 0;
  bool constant = true;  // second moment below the float floor: the samples are all equal
};

// Mean and unbiased variance from float-stored sums. The sums were rounded to float, so
// sumsq - sum^2/n carries a cancellation error of order sqrt(n) * FLT_EPSILON * sumsq: a
// smaller second moment is not resolvable and is raised to that floor (conservative).
Moments moments(const Image& im, const MomentLayout& l, size_t k, int x, int y) {
  Moments m;
  m.n = im.at(x, y, l.count);
  m.sum = im.at(x, y, l.sum[k]);
  m.sumsq = im.at(x, y, l.sumsq[k]);
  if (m.n <= 0) return m;
  m.mean = m.sum / m.n;
  if (m.n < 2) return m;
  double m2 = m.sumsq - m.sum * m.sum / m.n;
  double floor = 3.0 * std::sqrt(m.n) * double(FLT_EPSILON) * std::fabs(m.sumsq);
  m.constant = m2 <= floor;
  if (m.constant) m2 = floor;
  m.var = m2 / (m.n - 1.0);
  return m;
}

std::string fmtg(double v, const char* f = "%.6g") {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

nlohmann::json jnum(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

// Why the two images cannot be tested (empty: they can).
std::string welch_mismatch(const Image& a, const Image& b, const WelchOptions& opt,
                           const MomentLayout& la, const MomentLayout& lb) {
  if (a.width != b.width || a.height != b.height)
    return "size mismatch: " + std::to_string(a.width) + "x" + std::to_string(a.height) + " vs " +
           std::to_string(b.width) + "x" + std::to_string(b.height);
  if (opt.channels.empty()) return "no channel to test";
  if (la.complete() && lb.complete()) return {};
  auto missing = [&](const Image& im, const char* which) {
    std::string m;
    for (const auto& n : moment_channel_names(opt.channels))
      if (im.channel_index(n) < 0) m += (m.empty() ? "" : " ") + n;
    return m.empty() ? m : std::string("image ") + which + " lacks moment channels " + m;
  };
  const std::string ma = missing(a, "A"), mb = missing(b, "B");
  return ma + (ma.empty() || mb.empty() ? "" : "; ") + mb + " (render with --moments)";
}

// A pixel's test: its Sidak-corrected p, and the channel with the smallest p.
struct TestedPixel {
  int x, y;
  double p;
  int channel;
  WelchT w;
  double mean_a, mean_b;
};

// A t-test needs two samples per image, and moments that did not overflow.
bool testable(const Moments& ma, const Moments& mb) {
  return ma.n >= 2 && mb.n >= 2 && std::isfinite(ma.sumsq) && std::isfinite(mb.sumsq) &&
         std::isfinite(ma.sum) && std::isfinite(mb.sum);
}

bool same_moments(const Moments& u, const Moments& v) {
  return u.sum == v.sum && u.sumsq == v.sumsq && u.n == v.n;
}

// Two constant channels with the same value (to float rounding) are equal: their variances are
// only the float floor, so a t-test would call a rounding difference of the means significant.
bool constant_and_equal(const Moments& ma, const Moments& mb) {
  const double tol = 1e-5 * std::max(std::fabs(ma.mean), std::fabs(mb.mean));
  return ma.constant && mb.constant && std::fabs(ma.mean - mb.mean) <= tol;
}

// The pixel's test over its channels; false when every channel is constant and equal (nothing
// to test). Channels whose moments are identical to an earlier channel's in both images (a grey
// pixel's R G B) are one test, not several.
bool test_pixel(const std::vector<Moments>& ma, const std::vector<Moments>& mb, int x, int y,
                TestedPixel& out) {
  double pmin = 1.0;
  int kmin = 0;
  WelchT wmin;
  int distinct = 0;
  bool all_constant_equal = true;
  for (size_t k = 0; k < ma.size(); ++k) {
    bool dup = false;
    for (size_t j = 0; j < k && !dup; ++j)
      dup = same_moments(ma[j], ma[k]) && same_moments(mb[j], mb[k]);
    if (dup) continue;
    ++distinct;
    WelchT w;
    if (constant_and_equal(ma[k], mb[k])) {
      w = WelchT{0, 0, 1};
    } else {
      w = welch_t_test(ma[k].mean, ma[k].var, ma[k].n, mb[k].mean, mb[k].var, mb[k].n);
      all_constant_equal = false;
    }
    if (w.p < pmin || k == 0) {
      pmin = w.p;
      kmin = int(k);
      wmin = w;
    }
  }
  if (all_constant_equal) return false;
  out = {x,
         y,
         sidak_p(pmin, double(distinct)),
         kmin,
         wmin,
         ma[size_t(kmin)].mean,
         mb[size_t(kmin)].mean};
  return true;
}

// Tests every pixel; counts the skipped and constant ones in `r` and sums the tested pixels'
// mean differences per channel into `shift_sum`.
std::vector<TestedPixel> test_pixels(const Image& a, const Image& b, const MomentLayout& la,
                                     const MomentLayout& lb, WelchResult& r,
                                     std::vector<double>& shift_sum) {
  const size_t nch = shift_sum.size();
  std::vector<TestedPixel> tested;
  tested.reserve(size_t(r.pixels));
  std::vector<Moments> ma(nch), mb(nch);
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      bool skip = false;
      for (size_t k = 0; k < nch; ++k) {
        ma[k] = moments(a, la, k, x, y);
        mb[k] = moments(b, lb, k, x, y);
        if (!testable(ma[k], mb[k])) skip = true;
      }
      if (skip) {
        ++r.skipped_pixels;
        continue;
      }
      TestedPixel t;
      if (!test_pixel(ma, mb, x, y, t)) {
        ++r.constant_pixels;
        continue;
      }
      for (size_t k = 0; k < nch; ++k) shift_sum[k] += ma[k].mean - mb[k].mean;
      tested.push_back(t);
    }
  }
  return tested;
}

// The Sidak level over the tested pixels, the failing ones, the smallest p, the histogram and
// the mean shifts.
void summarize_tests(const std::vector<TestedPixel>& tested, const std::vector<double>& shift_sum,
                     const WelchOptions& opt, WelchResult& r) {
  const int bins = int(r.histogram.size());
  r.tested_pixels = int64_t(tested.size());
  r.alpha_per_test = sidak_alpha(opt.alpha, double(std::max<int64_t>(1, r.tested_pixels)));
  for (size_t k = 0; k < shift_sum.size(); ++k)
    r.mean_shift[k] = r.tested_pixels > 0 ? shift_sum[k] / double(r.tested_pixels) : 0.0;
  for (const auto& t : tested) {
    if (t.p < r.alpha_per_test) ++r.failing_pixels;
    r.min_p = std::min(r.min_p, t.p);
    int bin = std::min(bins - 1, std::max(0, int(t.p * bins)));
    ++r.histogram[size_t(bin)];
  }
  r.pass_fraction = r.tested_pixels > 0
                        ? double(r.tested_pixels - r.failing_pixels) / double(r.tested_pixels)
                        : 1.0;
}

// Smallest p first, ties in pixel order so the list does not depend on the sort.
void list_worst_pixels(std::vector<TestedPixel>& tested, const WelchOptions& opt, WelchResult& r) {
  size_t nworst = std::min(tested.size(), size_t(std::max(0, opt.worst_pixels)));
  std::partial_sort(tested.begin(), tested.begin() + std::ptrdiff_t(nworst), tested.end(),
                    [](const TestedPixel& u, const TestedPixel& v) {
                      if (u.p != v.p) return u.p < v.p;
                      return u.y != v.y ? u.y < v.y : u.x < v.x;
                    });
  for (size_t i = 0; i < nworst; ++i) {
    const auto& t = tested[i];
    r.worst.push_back(
        {t.x, t.y, t.p, opt.channels[size_t(t.channel)], t.mean_a, t.mean_b, t.w.t, t.w.df});
  }
}

// Under the null hypothesis the p-values are uniform: the chi-square of the histogram, and the
// binomial tail of its first bin (a small bias over many pixels piles up there).
void test_histogram_uniformity(WelchResult& r) {
  const int bins = int(r.histogram.size());
  if (r.tested_pixels <= 0 || bins <= 1) return;
  double expected = double(r.tested_pixels) / bins;
  double chi2 = 0;
  for (int64_t o : r.histogram) chi2 += (double(o) - expected) * (double(o) - expected) / expected;
  r.chi_square = chi2;
  r.chi_square_dof = bins - 1;
  r.uniformity_p = chi_square_survival(chi2, r.chi_square_dof);
  r.small_p_count = r.histogram[0];
  r.small_p_expected = expected;
  r.small_p_excess_p = binomial_upper_tail(r.small_p_count, r.tested_pixels, 1.0 / bins);
}

void set_welch_verdict(const WelchOptions& opt, WelchResult& r) {
  const int bins = int(r.histogram.size());
  if (r.failing_pixels > 0) {
    r.reasons.push_back(std::to_string(r.failing_pixels) + " of " +
                        std::to_string(r.tested_pixels) + " pixels differ significantly (p < " +
                        fmtg(r.alpha_per_test, "%.3g") + ", alpha " + fmtg(opt.alpha, "%.3g") +
                        " Sidak-corrected); smallest p " + fmtg(r.min_p, "%.3g"));
  }
  if (opt.check_small_p_excess && r.small_p_excess_p < opt.alpha) {
    r.reasons.push_back("excess of small p-values: " + std::to_string(r.small_p_count) +
                        " pixels with p < " + fmtg(1.0 / bins, "%.3g") + ", " +
                        fmtg(r.small_p_expected, "%.1f") + " expected (binomial p " +
                        fmtg(r.small_p_excess_p, "%.3g") + "): a bias spread over many pixels");
  }
  r.verdict = r.reasons.empty() ? DiffVerdict::kPass : DiffVerdict::kFail;
}

}  // namespace

WelchResult welch_compare(const Image& a, const Image& b, const WelchOptions& opt) {
  WelchResult r;
  r.options = opt;
  r.alpha = opt.alpha;
  r.width = a.width;
  r.height = a.height;
  r.histogram.assign(size_t(std::max(1, opt.histogram_bins)), 0);
  r.mean_shift.assign(opt.channels.size(), 0.0);
  const MomentLayout la = MomentLayout::find(a, opt.channels);
  const MomentLayout lb = MomentLayout::find(b, opt.channels);
  r.mismatch = welch_mismatch(a, b, opt, la, lb);
  if (!r.mismatch.empty()) {
    r.verdict = DiffVerdict::kMismatch;
    return r;
  }
  r.pixels = int64_t(a.width) * int64_t(a.height);
  std::vector<double> shift_sum(opt.channels.size(), 0.0);
  std::vector<TestedPixel> tested = test_pixels(a, b, la, lb, r, shift_sum);
  summarize_tests(tested, shift_sum, opt, r);
  list_worst_pixels(tested, opt, r);
  test_histogram_uniformity(r);
  set_welch_verdict(opt, r);
  return r;
}

std::string format_welch_summary(const WelchResult& r, const std::string& a_name,
                                 const std::string& b_name) {
  std::string s = "reyes diff --welch: " + a_name + " vs " + b_name + "\n";
  if (r.verdict == DiffVerdict::kMismatch) {
    s += "  MISMATCH: " + r.mismatch + "\n";
    return s;
  }
  s += "  size " + std::to_string(r.width) + "x" + std::to_string(r.height) + ", channels";
  for (const auto& c : r.options.channels) s += " " + c;
  s += "\n";
  s += "  tested pixels   " + std::to_string(r.tested_pixels) + " (constant " +
       std::to_string(r.constant_pixels) + ", skipped " + std::to_string(r.skipped_pixels) + ")\n";
  s += "  alpha           " + fmtg(r.alpha, "%.3g") + " -> per pixel " +
       fmtg(r.alpha_per_test, "%.3g") + " (Sidak)\n";
  s += "  failing pixels  " + std::to_string(r.failing_pixels) + "  (pass fraction " +
       fmtg(r.pass_fraction, "%.6f") + ")\n";
  s += "  smallest p      " + fmtg(r.min_p, "%.3g") + "\n";
  for (size_t k = 0; k < r.mean_shift.size(); ++k)
    s += "  mean shift " + r.options.channels[k] + "    " + fmtg(r.mean_shift[k], "%+.6g") + "\n";
  s += "  p histogram    ";
  for (int64_t h : r.histogram) s += " " + std::to_string(h);
  s += "\n";
  s += "  uniformity      chi2 " + fmtg(r.chi_square, "%.4g") + " (dof " +
       fmtg(r.chi_square_dof, "%.0f") + "), p " + fmtg(r.uniformity_p, "%.3g") + "\n";
  s += "  small p excess  " + std::to_string(r.small_p_count) + " observed, " +
       fmtg(r.small_p_expected, "%.1f") + " expected, p " + fmtg(r.small_p_excess_p, "%.3g") + "\n";
  for (const auto& w : r.worst) {
    if (w.p >= r.alpha_per_test) break;
    s += "    (" + std::to_string(w.x) + ", " + std::to_string(w.y) + ") " + w.channel + ": " +
         fmtg(w.mean_a) + " vs " + fmtg(w.mean_b) + ", t " + fmtg(w.t, "%.3g") + ", p " +
         fmtg(w.p, "%.3g") + "\n";
  }
  s += std::string("\n  verdict: ") + (r.verdict == DiffVerdict::kPass ? "PASS" : "FAIL") +
       " (exit " + std::to_string(r.exit_status()) + ")\n";
  for (const auto& why : r.reasons) s += "    - " + why + "\n";
  return s;
}

void to_json(nlohmann::json& j, const WelchResult& r) {
  j = nlohmann::json::object();
  j["test"] = "welch";
  j["verdict"] = verdict_name(r.verdict);
  j["exit_status"] = r.exit_status();
  if (r.verdict == DiffVerdict::kMismatch) j["mismatch"] = r.mismatch;
  j["reasons"] = r.reasons;
  j["channels"] = r.options.channels;
  j["width"] = r.width;
  j["height"] = r.height;
  j["pixels"] = r.pixels;
  j["tested_pixels"] = r.tested_pixels;
  j["constant_pixels"] = r.constant_pixels;
  j["skipped_pixels"] = r.skipped_pixels;
  j["alpha"] = r.alpha;
  j["alpha_per_test"] = jnum(r.alpha_per_test);
  j["failing_pixels"] = r.failing_pixels;
  j["pass_fraction"] = jnum(r.pass_fraction);
  j["min_p"] = jnum(r.min_p);
  j["mean_shift"] = nlohmann::json::object();
  for (size_t k = 0; k < r.mean_shift.size() && k < r.options.channels.size(); ++k)
    j["mean_shift"][r.options.channels[k]] = jnum(r.mean_shift[k]);
  j["histogram"] = r.histogram;
  j["chi_square"] = jnum(r.chi_square);
  j["chi_square_dof"] = r.chi_square_dof;
  j["uniformity_p"] = jnum(r.uniformity_p);
  j["small_p_count"] = r.small_p_count;
  j["small_p_expected"] = jnum(r.small_p_expected);
  j["small_p_excess_p"] = jnum(r.small_p_excess_p);
  nlohmann::json worst = nlohmann::json::array();
  for (const auto& w : r.worst)
    worst.push_back({{"x", w.x},
                     {"y", w.y},
                     {"p", jnum(w.p)},
                     {"channel", w.channel},
                     {"mean_a", jnum(w.mean_a)},
                     {"mean_b", jnum(w.mean_b)},
                     {"t", jnum(w.t)},
                     {"df", jnum(w.df)}});
  j["worst"] = worst;
}

}  // namespace reyes
