// Image error metrics and the idiff-style regression verdict (tier T3, docs/architecture.md).
// See docs/image-metrics.md for what each number means.
#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "reyes/frame/image.h"

namespace reyes {

// A DiffVerdict's integer value is its exit status (reyes/compare/exit_codes.h: kExitOk,
// kExitWarn, kExitFail, kExitNotComparable).
enum class DiffVerdict : int { kPass = 0, kWarn = 1, kFail = 2, kMismatch = 3 };

const char* verdict_name(DiffVerdict v);  // "pass" | "warn" | "fail" | "mismatch"

// Thresholds, named like oiiotool/idiff's options. A pixel warns (fails) when, in any compared
// channel, |test-ref| > warn (fail) AND |test-ref| / max(|ref|, 1e-6) > warn_relative
// (fail_relative). Percentages are of all pixels, in [0, 100].
struct DiffThresholds {
  double fail = 0.004;
  double fail_relative = 0.0;
  double fail_percent = 0.0;
  double warn = 0.002;
  double warn_relative = 0.0;
  double warn_percent = 0.0;
  double hardfail = std::numeric_limits<double>::infinity();  // any |test-ref| above: fail
  // Channels to compare. Empty: R G B A (plus Z when include_z), each one that either image has;
  // a default channel present in only one image is a mismatch. Given explicitly: every listed
  // channel must be in both images.
  std::vector<std::string> channels;
  bool include_z = false;
};

struct ChannelDiff {
  std::string name;
  double mean_abs_error = 0, rmse = 0, max_abs_error = 0;
  double mean_test = 0, mean_reference = 0;
  double mean_shift = 0;  // mean(test) - mean(reference)
  int64_t nan_test = 0, inf_test = 0, nan_reference = 0, inf_reference = 0;
};

struct DiffResult {
  DiffVerdict verdict = DiffVerdict::kPass;
  std::string mismatch;              // why, when verdict == kMismatch
  std::vector<std::string> reasons;  // why the verdict is warn/fail, one line each
  DiffThresholds thresholds;

  int width = 0, height = 0;
  std::vector<std::string> channels;  // the channels compared
  int64_t pixels = 0;

  // Over every compared (pixel, channel) value where both images are finite.
  double mean_abs_error = 0, rmse = 0;
  double psnr = std::numeric_limits<double>::infinity();  // peak 1, values clamped to [0,1]
  double rel_mse = 0;                                     // mean((t-r)^2 / (r^2 + 1e-2))
  bool identical = false;  // every compared value equal (bitwise-equal non-finite values too)

  double max_abs_error = 0;  // its place (-1 when no finite value)
  int max_x = -1, max_y = -1;
  std::string max_channel;
  double max_test_value = 0, max_reference_value = 0;

  int64_t warn_pixels = 0, fail_pixels = 0;  // a fail pixel also counts as a warn pixel
  double warn_percent = 0, fail_percent = 0;
  int64_t hardfail_pixels = 0;  // pixels with some |t-r| > hardfail

  int64_t nan_test = 0, inf_test = 0, nan_reference = 0, inf_reference = 0;
  std::vector<ChannelDiff> per_channel;

  int exit_status() const { return int(verdict); }
};

// `test` is the new image, `reference` the stored one (relative errors divide by reference).
DiffResult compare(const Image& test, const Image& reference,
                   const DiffThresholds& thresholds = {});

// The channels compare() would use, or a non-empty `error` describing the mismatch.
std::vector<std::string> diff_channels(const Image& test, const Image& reference,
                                       const DiffThresholds& thresholds, std::string* error);

// |test - reference| per compared channel (same channel names); NaN where either is non-finite
// and they differ. Images must have equal sizes and hold `channels`.
Image abs_difference_image(const Image& test, const Image& reference,
                           const std::vector<std::string>& channels);

// Per pixel, the largest |test - reference| over `channels` (width*height values, row major;
// +inf where a value is non-finite in one image and differs from the other).
std::vector<float> max_abs_error_map(const Image& test, const Image& reference,
                                     const std::vector<std::string>& channels);

// A readable multi-line summary (the `reyes diff` table); PSNR of identical images prints "+inf".
std::string format_summary(const DiffResult& result, const std::string& test_name = "test",
                           const std::string& reference_name = "reference");

// JSON: every field above; non-finite numbers are written as null (psnr with "identical").
void to_json(nlohmann::json& j, const DiffThresholds& t);
void to_json(nlohmann::json& j, const DiffResult& r);

}  // namespace reyes
