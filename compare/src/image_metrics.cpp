#include "reyes/compare/image_metrics.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

namespace reyes {

const char* verdict_name(DiffVerdict v) {
  switch (v) {
    case DiffVerdict::kPass:
      return "pass";
    case DiffVerdict::kWarn:
      return "warn";
    case DiffVerdict::kFail:
      return "fail";
    case DiffVerdict::kMismatch:
      return "mismatch";
  }
  return "?";
}

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// %.6g, but never "nan"/"-nan": non-finite values print as +inf / -inf / nan explicitly.
std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  return fmt("%.6g", v);
}

nlohmann::json jnum(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

bool same_nonfinite(float a, float b) {
  return (std::isnan(a) && std::isnan(b)) || (std::isinf(a) && a == b);
}

void count_nonfinite(float v, int64_t& nan, int64_t& inf) {
  if (std::isnan(v))
    ++nan;
  else if (std::isinf(v))
    ++inf;
}

}  // namespace

std::vector<std::string> diff_channels(const Image& test, const Image& reference,
                                       const DiffThresholds& thresholds, std::string* error) {
  std::vector<std::string> out;
  std::string err;
  if (!thresholds.channels.empty()) {
    std::set<std::string> seen;
    for (const auto& c : thresholds.channels) {
      if (!seen.insert(c).second) continue;
      bool in_t = test.channel_index(c) >= 0, in_r = reference.channel_index(c) >= 0;
      if (!in_t || !in_r) {
        if (!err.empty()) err += "; ";
        err += "channel '" + c + "' is missing from " +
               std::string(!in_t && !in_r ? "both images"
                                          : (!in_t ? "the test image" : "the reference image"));
        continue;
      }
      out.push_back(c);
    }
  } else {
    std::vector<std::string> wanted = {"R", "G", "B", "A"};
    if (thresholds.include_z) wanted.push_back("Z");
    for (const auto& c : wanted) {
      bool in_t = test.channel_index(c) >= 0, in_r = reference.channel_index(c) >= 0;
      if (in_t && in_r) {
        out.push_back(c);
      } else if (in_t != in_r) {
        if (!err.empty()) err += "; ";
        err += "channel '" + c + "' is only in the " +
               std::string(in_t ? "test image" : "reference image");
      }
    }
    if (out.empty() && err.empty())
      err = std::string("no channel to compare: neither image has any of R G B A") +
            (thresholds.include_z ? " Z" : "");
  }
  if (out.empty() && err.empty()) err = "no channel to compare";
  if (error) *error = err;
  if (!err.empty()) out.clear();
  return out;
}

namespace {

bool well_formed(const Image& im) {
  return im.width >= 0 && im.height >= 0 &&
         im.data.size() == size_t(im.width) * size_t(im.height) * im.channels.size();
}

// Why the two images cannot be compared pixel by pixel at all (empty: they can).
std::string shape_mismatch(const Image& test, const Image& reference) {
  if (!well_formed(test) || !well_formed(reference))
    return std::string("malformed ") + (well_formed(test) ? "reference" : "test") +
           " image: pixel data does not match its size and channels";
  if (test.width != reference.width || test.height != reference.height)
    return "size mismatch: test is " + std::to_string(test.width) + "x" +
           std::to_string(test.height) + ", reference is " + std::to_string(reference.width) + "x" +
           std::to_string(reference.height);
  return {};
}

// What the pixel loop sums, per channel and over every channel, of the values both images have
// finite; the non-finite ones only count.
struct DiffSums {
  explicit DiffSums(size_t nch)
      : finite_count(nch, 0), sum_abs(nch, 0), sum_sq(nch, 0), sum_t(nch, 0), sum_r(nch, 0) {}
  std::vector<int64_t> finite_count;
  std::vector<double> sum_abs, sum_sq, sum_t, sum_r;
  double total_abs = 0, total_sq = 0, total_sq_clamped = 0, total_rel = 0;
  int64_t total_finite = 0;
  int64_t nonfinite_mismatch = 0;  // reference non-finite where the test is finite
  bool identical = true;
};

// The limits some channel of one pixel exceeds.
struct PixelExcess {
  bool warn = false, fail = false, hard = false;
};

// A pair with a non-finite side differs unless both are the same NaN or Inf; such a difference
// has no size, so it warns and fails the pixel whatever the thresholds.
void add_nonfinite_pair(float t, float rv, DiffSums& s, PixelExcess& px) {
  if (same_nonfinite(t, rv)) return;
  s.identical = false;
  px.warn = px.fail = true;
  if (std::isfinite(t)) ++s.nonfinite_mismatch;  // only the reference is non-finite
}

void add_finite_pair(double a, double b, int x, int y, size_t k, const DiffThresholds& th,
                     DiffSums& s, PixelExcess& px, DiffResult& r) {
  const double d = std::fabs(a - b);
  if (d != 0) s.identical = false;
  const double rel = d / std::max(std::fabs(b), 1e-6);
  if (d > th.warn && rel > th.warn_relative) px.warn = true;
  if (d > th.fail && rel > th.fail_relative) px.fail = true;
  if (d > th.hardfail) px.hard = true;
  ++s.finite_count[k];
  s.sum_abs[k] += d;
  s.sum_sq[k] += d * d;
  s.sum_t[k] += a;
  s.sum_r[k] += b;
  r.per_channel[k].max_abs_error = std::max(r.per_channel[k].max_abs_error, d);
  ++s.total_finite;
  s.total_abs += d;
  s.total_sq += d * d;
  const double ac = std::clamp(a, 0.0, 1.0), bc = std::clamp(b, 0.0, 1.0);
  s.total_sq_clamped += (ac - bc) * (ac - bc);
  s.total_rel += d * d / (b * b + 1e-2);
  if (d > r.max_abs_error) {
    r.max_abs_error = d;
    r.max_x = x;
    r.max_y = y;
    r.max_channel = r.channels[k];
    r.max_test_value = a;
    r.max_reference_value = b;
  }
}

// Every compared value of every pixel into `s`, and the warn/fail/hard-fail pixel counts,
// non-finite counts and the largest error into `r`.
void accumulate_pixels(const Image& test, const Image& reference, const DiffThresholds& th,
                       DiffSums& s, DiffResult& r) {
  const size_t nch = r.channels.size();
  std::vector<int> ti(nch), ri(nch);
  for (size_t k = 0; k < nch; ++k) {
    ti[k] = test.channel_index(r.channels[k]);
    ri[k] = reference.channel_index(r.channels[k]);
  }
  for (int y = 0; y < test.height; ++y) {
    for (int x = 0; x < test.width; ++x) {
      PixelExcess px;
      for (size_t k = 0; k < nch; ++k) {
        const float t = test.at(x, y, ti[k]);
        const float rv = reference.at(x, y, ri[k]);
        ChannelDiff& cd = r.per_channel[k];
        count_nonfinite(t, cd.nan_test, cd.inf_test);
        count_nonfinite(rv, cd.nan_reference, cd.inf_reference);
        if (!std::isfinite(t) || !std::isfinite(rv))
          add_nonfinite_pair(t, rv, s, px);
        else
          add_finite_pair(t, rv, x, y, k, th, s, px, r);
      }
      if (px.warn || px.fail) ++r.warn_pixels;
      if (px.fail) ++r.fail_pixels;
      if (px.hard) ++r.hardfail_pixels;
    }
  }
}

// Means per channel, and the images' non-finite counts as the channels' sums.
void summarize_channels(const DiffSums& s, DiffResult& r) {
  for (size_t k = 0; k < r.channels.size(); ++k) {
    ChannelDiff& cd = r.per_channel[k];
    cd.name = r.channels[k];
    const double n = double(s.finite_count[k]);
    if (n > 0) {
      cd.mean_abs_error = s.sum_abs[k] / n;
      cd.rmse = std::sqrt(s.sum_sq[k] / n);
      cd.mean_test = s.sum_t[k] / n;
      cd.mean_reference = s.sum_r[k] / n;
      cd.mean_shift = cd.mean_test - cd.mean_reference;
    }
    r.nan_test += cd.nan_test;
    r.inf_test += cd.inf_test;
    r.nan_reference += cd.nan_reference;
    r.inf_reference += cd.inf_reference;
  }
}

void summarize_totals(const DiffSums& s, DiffResult& r) {
  if (s.total_finite > 0) {
    const double n = double(s.total_finite);
    r.mean_abs_error = s.total_abs / n;
    r.rmse = std::sqrt(s.total_sq / n);
    r.rel_mse = s.total_rel / n;
    const double mse = s.total_sq_clamped / n;
    r.psnr = mse > 0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
  }
  r.identical = s.identical;
  if (r.pixels > 0) {
    r.warn_percent = 100.0 * double(r.warn_pixels) / double(r.pixels);
    r.fail_percent = 100.0 * double(r.fail_pixels) / double(r.pixels);
  }
}

// "N pixels (p%) fail (error > x and relative > y); allowed z%", for `what` "fail" or "warn".
std::string excess_reason(int64_t pixels, double percent, const char* what, double limit,
                          double relative, double allowed) {
  return std::to_string(pixels) + " pixels (" + fmt("%.4g", percent) + "%) " + what + " (error > " +
         num(limit) + (relative > 0 ? " and relative > " + num(relative) : "") + "); allowed " +
         num(allowed) + "%";
}

// Why the test image fails, one line each; none when it does not.
std::vector<std::string> failure_reasons(const DiffResult& r, const DiffThresholds& th,
                                         int64_t nonfinite_mismatch) {
  std::vector<std::string> reasons;
  if (r.nan_test + r.inf_test > 0)
    reasons.push_back("the test image has " + std::to_string(r.nan_test) + " NaN and " +
                      std::to_string(r.inf_test) + " Inf values");
  if (nonfinite_mismatch > 0)
    reasons.push_back("the reference image has " + std::to_string(r.nan_reference) + " NaN and " +
                      std::to_string(r.inf_reference) + " Inf values; " +
                      std::to_string(nonfinite_mismatch) +
                      " of them where the test image is finite");
  if (r.hardfail_pixels > 0)
    reasons.push_back(std::to_string(r.hardfail_pixels) + " pixels exceed the hard-fail limit " +
                      num(th.hardfail) + " (max error " + num(r.max_abs_error) + ")");
  if (r.fail_percent > th.fail_percent)
    reasons.push_back(excess_reason(r.fail_pixels, r.fail_percent, "fail", th.fail,
                                    th.fail_relative, th.fail_percent));
  return reasons;
}

// Fail on any failure reason; otherwise warn only when too many pixels warn.
void set_verdict(const DiffThresholds& th, int64_t nonfinite_mismatch, DiffResult& r) {
  r.reasons = failure_reasons(r, th, nonfinite_mismatch);
  if (!r.reasons.empty()) {
    r.verdict = DiffVerdict::kFail;
  } else if (r.warn_percent > th.warn_percent) {
    r.verdict = DiffVerdict::kWarn;
    r.reasons.push_back(excess_reason(r.warn_pixels, r.warn_percent, "warn", th.warn,
                                      th.warn_relative, th.warn_percent));
  } else {
    r.verdict = DiffVerdict::kPass;
  }
}

}  // namespace

DiffResult compare(const Image& test, const Image& reference, const DiffThresholds& th) {
  DiffResult r;
  r.thresholds = th;
  r.width = test.width;
  r.height = test.height;
  r.mismatch = shape_mismatch(test, reference);
  if (r.mismatch.empty()) r.channels = diff_channels(test, reference, th, &r.mismatch);
  if (!r.mismatch.empty()) {
    r.verdict = DiffVerdict::kMismatch;
    return r;
  }
  r.per_channel.resize(r.channels.size());
  r.pixels = int64_t(test.width) * int64_t(test.height);
  r.max_abs_error = -1;  // below any error, so the first finite value sets its place
  DiffSums sums(r.channels.size());
  accumulate_pixels(test, reference, th, sums, r);
  if (r.max_abs_error < 0) r.max_abs_error = 0;
  summarize_channels(sums, r);
  summarize_totals(sums, r);
  set_verdict(th, sums.nonfinite_mismatch, r);
  return r;
}

Image abs_difference_image(const Image& test, const Image& reference,
                           const std::vector<std::string>& channels) {
  Image out(test.width, test.height, channels);
  std::vector<int> ti, ri;
  for (const auto& c : channels) {
    ti.push_back(test.channel_index(c));
    ri.push_back(reference.channel_index(c));
    if (ti.back() < 0 || ri.back() < 0)
      throw std::invalid_argument("abs_difference_image: channel '" + c + "' is missing");
  }
  if (test.width != reference.width || test.height != reference.height)
    throw std::invalid_argument("abs_difference_image: image sizes differ");
  for (int y = 0; y < test.height; ++y)
    for (int x = 0; x < test.width; ++x)
      for (size_t k = 0; k < channels.size(); ++k) {
        float a = test.at(x, y, ti[k]), b = reference.at(x, y, ri[k]);
        float d;
        if (std::isfinite(a) && std::isfinite(b))
          d = std::fabs(a - b);
        else
          d = same_nonfinite(a, b) ? 0.0f : std::numeric_limits<float>::quiet_NaN();
        out.at(x, y, int(k)) = d;
      }
  return out;
}

std::vector<float> max_abs_error_map(const Image& test, const Image& reference,
                                     const std::vector<std::string>& channels) {
  Image d = abs_difference_image(test, reference, channels);
  std::vector<float> out(size_t(d.width) * size_t(d.height), 0.0f);
  const size_t nc = channels.size();
  for (size_t i = 0; i < out.size(); ++i) {
    float m = 0;
    for (size_t k = 0; k < nc; ++k) {
      float v = d.data[i * nc + k];
      if (std::isnan(v)) v = std::numeric_limits<float>::infinity();
      m = std::max(m, v);
    }
    out[i] = m;
  }
  return out;
}

std::string format_summary(const DiffResult& r, const std::string& test_name,
                           const std::string& reference_name) {
  std::string s;
  s += "reyes diff: " + test_name + " vs " + reference_name + "\n";
  if (r.verdict == DiffVerdict::kMismatch) {
    s += "  MISMATCH: " + r.mismatch + "\n";
    return s;
  }
  char line[256];
  s += "  size " + std::to_string(r.width) + "x" + std::to_string(r.height) + ", channels";
  for (const auto& c : r.channels) s += " " + c;
  s += "\n\n";
  std::snprintf(line, sizeof line, "  %-8s %12s %12s %12s %13s %13s %9s\n", "channel", "mean abs",
                "rmse", "max abs", "mean test", "mean shift", "nan/inf");
  s += line;
  for (const auto& c : r.per_channel) {
    std::string nf = std::to_string(c.nan_test + c.inf_test);
    if (c.nan_reference + c.inf_reference > 0)
      nf += " (ref " + std::to_string(c.nan_reference + c.inf_reference) + ")";
    std::snprintf(line, sizeof line, "  %-8s %12s %12s %12s %13s %13s %9s\n", c.name.c_str(),
                  num(c.mean_abs_error).c_str(), num(c.rmse).c_str(), num(c.max_abs_error).c_str(),
                  num(c.mean_test).c_str(),
                  (c.mean_shift > 0 ? "+" + num(c.mean_shift) : num(c.mean_shift)).c_str(),
                  nf.c_str());
    s += line;
  }
  s += "\n";
  s += "  mean abs error  " + num(r.mean_abs_error) + "\n";
  s += "  rmse            " + num(r.rmse) + "\n";
  s += "  psnr            " + (std::isinf(r.psnr) ? std::string("+inf") : fmt("%.3f", r.psnr)) +
       " dB" + (r.identical ? "  (identical)" : "") + "\n";
  s += "  relMSE          " + num(r.rel_mse) + "\n";
  if (r.max_x >= 0 && r.max_abs_error > 0) {
    s += "  max abs error   " + num(r.max_abs_error) + " at (" + std::to_string(r.max_x) + ", " +
         std::to_string(r.max_y) + ") channel " + r.max_channel + ": test " +
         num(r.max_test_value) + ", reference " + num(r.max_reference_value) + "\n";
  } else {
    s += "  max abs error   " + num(r.max_abs_error) + "\n";
  }
  const DiffThresholds& t = r.thresholds;
  std::snprintf(line, sizeof line, "  warn pixels     %lld (%.4g%%)  [> %s%s, allowed %s%%]\n",
                (long long)r.warn_pixels, r.warn_percent, num(t.warn).c_str(),
                t.warn_relative > 0 ? (" & rel > " + num(t.warn_relative)).c_str() : "",
                num(t.warn_percent).c_str());
  s += line;
  std::snprintf(line, sizeof line, "  fail pixels     %lld (%.4g%%)  [> %s%s, allowed %s%%]\n",
                (long long)r.fail_pixels, r.fail_percent, num(t.fail).c_str(),
                t.fail_relative > 0 ? (" & rel > " + num(t.fail_relative)).c_str() : "",
                num(t.fail_percent).c_str());
  s += line;
  if (std::isfinite(t.hardfail) || r.hardfail_pixels > 0)
    s += "  hardfail pixels " + std::to_string(r.hardfail_pixels) + "  [> " + num(t.hardfail) +
         "]\n";
  s += "  nan/inf         test " + std::to_string(r.nan_test) + "/" + std::to_string(r.inf_test) +
       ", reference " + std::to_string(r.nan_reference) + "/" + std::to_string(r.inf_reference) +
       "\n";
  std::string v = verdict_name(r.verdict);
  std::transform(v.begin(), v.end(), v.begin(),
                 [](unsigned char ch) { return char(std::toupper(ch)); });
  s += "\n  verdict: " + v + " (exit " + std::to_string(r.exit_status()) + ")\n";
  for (const auto& why : r.reasons) s += "    - " + why + "\n";
  return s;
}

void to_json(nlohmann::json& j, const DiffThresholds& t) {
  j = nlohmann::json{{"fail", jnum(t.fail)},
                     {"failrelative", jnum(t.fail_relative)},
                     {"failpercent", jnum(t.fail_percent)},
                     {"warn", jnum(t.warn)},
                     {"warnrelative", jnum(t.warn_relative)},
                     {"warnpercent", jnum(t.warn_percent)},
                     {"hardfail", jnum(t.hardfail)},  // null: no hard-fail limit
                     {"channels", t.channels},
                     {"include_z", t.include_z}};
}

void to_json(nlohmann::json& j, const DiffResult& r) {
  j = nlohmann::json::object();
  j["verdict"] = verdict_name(r.verdict);
  j["exit_status"] = r.exit_status();
  if (r.verdict == DiffVerdict::kMismatch) j["mismatch"] = r.mismatch;
  j["reasons"] = r.reasons;
  j["thresholds"] = r.thresholds;
  j["width"] = r.width;
  j["height"] = r.height;
  j["channels"] = r.channels;
  j["pixels"] = r.pixels;
  j["mean_abs_error"] = jnum(r.mean_abs_error);
  j["rmse"] = jnum(r.rmse);
  j["psnr"] = jnum(r.psnr);  // null when infinite (no clamped difference at all)
  j["identical"] = r.identical;
  j["rel_mse"] = jnum(r.rel_mse);
  nlohmann::json mx = {{"value", jnum(r.max_abs_error)}};
  if (r.max_x >= 0) {
    mx["x"] = r.max_x;
    mx["y"] = r.max_y;
    mx["channel"] = r.max_channel;
    mx["test"] = jnum(r.max_test_value);
    mx["reference"] = jnum(r.max_reference_value);
  }
  j["max_abs_error"] = mx;
  j["warn_pixels"] = r.warn_pixels;
  j["warn_percent"] = r.warn_percent;
  j["fail_pixels"] = r.fail_pixels;
  j["fail_percent"] = r.fail_percent;
  j["hardfail_pixels"] = r.hardfail_pixels;
  j["nan_test"] = r.nan_test;
  j["inf_test"] = r.inf_test;
  j["nan_reference"] = r.nan_reference;
  j["inf_reference"] = r.inf_reference;
  nlohmann::json pc = nlohmann::json::array();
  for (const auto& c : r.per_channel)
    pc.push_back({{"name", c.name},
                  {"mean_abs_error", jnum(c.mean_abs_error)},
                  {"rmse", jnum(c.rmse)},
                  {"max_abs_error", jnum(c.max_abs_error)},
                  {"mean_test", jnum(c.mean_test)},
                  {"mean_reference", jnum(c.mean_reference)},
                  {"mean_shift", jnum(c.mean_shift)},
                  {"nan_test", c.nan_test},
                  {"inf_test", c.inf_test},
                  {"nan_reference", c.nan_reference},
                  {"inf_reference", c.inf_reference}});
  j["per_channel"] = pc;
}

}  // namespace reyes
