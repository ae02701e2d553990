// Image error metrics, the idiff-style verdict, the heatmap and `reyes diff`'s exit statuses.
#include "reyes/compare/image_metrics.h"

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "reyes/compare/commands.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/compare/heatmap.h"
#include "reyes/compare/welch_test.h"
#include "reyes/io/image_io.h"
#include "scratch_dir.h"

namespace fs = std::filesystem;
using reyes::DiffResult;
using reyes::DiffThresholds;
using reyes::DiffVerdict;
using reyes::Image;
using reyes::kExitBadInput;
using reyes::kExitCannotWrite;
using reyes::kExitNoInput;

namespace {

// "nan" printed as a value (the "nan/inf" column title is allowed).
bool prints_nan(const std::string& text) {
  for (size_t i = text.find("nan"); i != std::string::npos; i = text.find("nan", i + 1))
    if (i + 3 >= text.size() || text[i + 3] != '/') return true;
  return false;
}

Image flat(int w, int h, float v, std::vector<std::string> ch = {"R", "G", "B", "A"}) {
  Image im(w, h, std::move(ch));
  for (float& x : im.data) x = v;
  return im;
}

}  // namespace

TEST(ImageMetrics, HandComputedValues) {
  Image ref = flat(2, 1, 0.5f);
  Image test = ref;
  test.at(0, 0, 0) = 0.6f;  // R: +0.1
  test.at(1, 0, 1) = 0.3f;  // G: -0.2
  DiffResult r = reyes::compare(test, ref);
  ASSERT_EQ(r.channels, (std::vector<std::string>{"R", "G", "B", "A"}));
  // 8 values; differences 0.1 and 0.2.
  EXPECT_NEAR(r.mean_abs_error, 0.3 / 8, 1e-7);
  EXPECT_NEAR(r.rmse, std::sqrt(0.05 / 8), 1e-7);
  EXPECT_NEAR(r.psnr, 10 * std::log10(8 / 0.05), 1e-5);  // 22.0412 dB
  EXPECT_NEAR(r.rel_mse, (0.01 / 0.26 + 0.04 / 0.26) / 8, 1e-7);
  EXPECT_NEAR(r.max_abs_error, 0.2, 1e-7);
  EXPECT_EQ(r.max_x, 1);
  EXPECT_EQ(r.max_y, 0);
  EXPECT_EQ(r.max_channel, "G");
  EXPECT_NEAR(r.max_test_value, 0.3, 1e-7);
  EXPECT_NEAR(r.max_reference_value, 0.5, 1e-7);
  ASSERT_EQ(r.per_channel.size(), 4u);
  EXPECT_NEAR(r.per_channel[0].mean_shift, 0.05, 1e-7);
  EXPECT_NEAR(r.per_channel[1].mean_shift, -0.1, 1e-7);
  EXPECT_NEAR(r.per_channel[1].mean_abs_error, 0.1, 1e-7);
  EXPECT_EQ(r.per_channel[2].max_abs_error, 0.0);
  EXPECT_EQ(r.fail_pixels, 2);
  EXPECT_EQ(r.warn_pixels, 2);
  EXPECT_DOUBLE_EQ(r.fail_percent, 100.0);
  EXPECT_EQ(r.verdict, DiffVerdict::kFail);
  EXPECT_FALSE(r.identical);
}

TEST(ImageMetrics, IdenticalImagesHaveInfinitePsnrAndNoNan) {
  Image a = flat(3, 3, 0.25f);
  DiffResult r = reyes::compare(a, a);
  EXPECT_EQ(r.verdict, DiffVerdict::kPass);
  EXPECT_TRUE(r.identical);
  EXPECT_TRUE(std::isinf(r.psnr) && r.psnr > 0);
  EXPECT_EQ(r.mean_abs_error, 0.0);
  EXPECT_EQ(r.max_abs_error, 0.0);
  std::string text = reyes::format_summary(r);
  EXPECT_NE(text.find("+inf"), std::string::npos) << text;
  EXPECT_FALSE(prints_nan(text)) << text;
  nlohmann::json j = r;
  EXPECT_TRUE(j["psnr"].is_null());
  EXPECT_TRUE(j["identical"].get<bool>());
  EXPECT_EQ(j["verdict"], "pass");
  EXPECT_EQ(j.dump().find("NaN"), std::string::npos);
}

TEST(ImageMetrics, PsnrClampsToLdrButOtherMetricsDoNot) {
  Image ref = flat(1, 1, 1.5f, {"R"});
  Image test = flat(1, 1, 2.0f, {"R"});
  DiffThresholds t;
  t.channels = {"R"};
  DiffResult r = reyes::compare(test, ref, t);
  EXPECT_TRUE(std::isinf(r.psnr));  // both clamp to 1
  EXPECT_FALSE(r.identical);
  EXPECT_NEAR(r.mean_abs_error, 0.5, 1e-9);
  nlohmann::json j = r;
  EXPECT_TRUE(j["psnr"].is_null());
  EXPECT_FALSE(j["identical"].get<bool>());
}

TEST(ImageMetrics, WarnAndFailNeedBothAbsoluteAndRelativeExcess) {
  Image ref = flat(10, 10, 10.0f);
  Image test = ref;
  test.at(4, 4, 2) = 10.003f;  // abs 0.003 (> warn 0.002, < fail 0.004), relative 3e-4
  DiffThresholds t;
  t.warn_relative = 1e-3;  // relative not exceeded: no warning
  DiffResult r = reyes::compare(test, ref, t);
  EXPECT_EQ(r.warn_pixels, 0);
  EXPECT_EQ(r.verdict, DiffVerdict::kPass);
  t.warn_relative = 1e-4;  // both exceeded
  r = reyes::compare(test, ref, t);
  EXPECT_EQ(r.warn_pixels, 1);
  EXPECT_EQ(r.fail_pixels, 0);
  EXPECT_DOUBLE_EQ(r.warn_percent, 1.0);
  EXPECT_EQ(r.verdict, DiffVerdict::kWarn);
  t.warn_percent = 1.0;  // allowed: 1% is not more than 1%
  EXPECT_EQ(reyes::compare(test, ref, t).verdict, DiffVerdict::kPass);
  // An absolute error below the threshold never warns, whatever the relative error.
  Image small_ref = flat(2, 2, 1e-5f);
  Image small_test = flat(2, 2, 2e-5f);
  DiffResult s = reyes::compare(small_test, small_ref);
  EXPECT_EQ(s.warn_pixels, 0);
  EXPECT_EQ(s.verdict, DiffVerdict::kPass);
}

TEST(ImageMetrics, FailPercentAndHardFail) {
  Image ref = flat(10, 10, 0.5f);
  Image test = ref;
  test.at(1, 2, 0) = 0.51f;  // fails (0.01 > 0.004)
  DiffThresholds t;
  EXPECT_EQ(reyes::compare(test, ref, t).verdict, DiffVerdict::kFail);
  t.fail_percent = 2.0;  // 1% allowed to fail -> only the warn rule is left
  DiffResult r = reyes::compare(test, ref, t);
  EXPECT_EQ(r.fail_pixels, 1);
  EXPECT_EQ(r.verdict, DiffVerdict::kWarn);
  t.warn_percent = 2.0;
  EXPECT_EQ(reyes::compare(test, ref, t).verdict, DiffVerdict::kPass);
  t.hardfail = 0.005;  // but no error may exceed the hard-fail limit
  r = reyes::compare(test, ref, t);
  EXPECT_EQ(r.hardfail_pixels, 1);
  EXPECT_EQ(r.verdict, DiffVerdict::kFail);
  EXPECT_FALSE(r.reasons.empty());
}

TEST(ImageMetrics, NanAndInfAreCountedAndFailTheTestImage) {
  Image ref = flat(4, 4, 0.5f);
  Image test = ref;
  test.at(0, 0, 0) = std::numeric_limits<float>::quiet_NaN();
  test.at(1, 0, 1) = std::numeric_limits<float>::infinity();
  test.at(2, 0, 1) = -std::numeric_limits<float>::infinity();
  DiffThresholds t;
  t.fail_percent = 100;
  t.warn_percent = 100;
  DiffResult r = reyes::compare(test, ref, t);
  EXPECT_EQ(r.nan_test, 1);
  EXPECT_EQ(r.inf_test, 2);
  EXPECT_EQ(r.nan_reference, 0);
  EXPECT_EQ(r.verdict, DiffVerdict::kFail);
  EXPECT_TRUE(std::isfinite(r.mean_abs_error));  // statistics skip non-finite values
  EXPECT_EQ(r.mean_abs_error, 0.0);
  std::string text = reyes::format_summary(r);
  EXPECT_FALSE(prints_nan(text)) << text;

  // NaN only in the reference where the test is finite: reported, and fails too.
  Image ref2 = ref;
  ref2.at(3, 3, 2) = std::numeric_limits<float>::quiet_NaN();
  DiffResult r2 = reyes::compare(ref, ref2, t);
  EXPECT_EQ(r2.nan_test, 0);
  EXPECT_EQ(r2.nan_reference, 1);
  EXPECT_EQ(r2.verdict, DiffVerdict::kFail);
}

TEST(ImageMetrics, MaxErrorPosition) {
  Image ref = flat(4, 3, 0.0f);
  Image test = ref;
  test.at(0, 0, 0) = 0.1f;
  test.at(2, 1, 2) = -0.7f;  // the largest
  test.at(3, 2, 3) = 0.3f;
  DiffResult r = reyes::compare(test, ref);
  EXPECT_EQ(r.max_x, 2);
  EXPECT_EQ(r.max_y, 1);
  EXPECT_EQ(r.max_channel, "B");
  EXPECT_NEAR(r.max_test_value, -0.7, 1e-7);
  EXPECT_EQ(r.max_reference_value, 0.0);
  nlohmann::json j = r;
  EXPECT_EQ(j["max_abs_error"]["x"], 2);
  EXPECT_EQ(j["max_abs_error"]["channel"], "B");
}

TEST(ImageMetrics, SizeAndChannelMismatches) {
  EXPECT_EQ(reyes::compare(flat(2, 2, 0), flat(2, 3, 0)).verdict, DiffVerdict::kMismatch);
  Image rgb = flat(2, 2, 0, {"R", "G", "B"});
  Image rgba = flat(2, 2, 0);
  DiffResult r = reyes::compare(rgb, rgba);
  EXPECT_EQ(r.verdict, DiffVerdict::kMismatch);
  EXPECT_NE(r.mismatch.find("'A'"), std::string::npos) << r.mismatch;
  EXPECT_EQ(r.exit_status(), 3);
  // Channels absent from both images are simply not compared.
  EXPECT_EQ(reyes::compare(rgb, rgb).verdict, DiffVerdict::kPass);
  DiffThresholds t;
  t.channels = {"R", "X"};
  EXPECT_EQ(reyes::compare(rgba, rgba, t).verdict, DiffVerdict::kMismatch);
  // Z only when asked for.
  Image z1 = flat(2, 2, 0.5f, {"R", "G", "B", "A", "Z"}), z2 = z1;
  z2.at(1, 1, 4) = 9.0f;
  EXPECT_EQ(reyes::compare(z1, z2).verdict, DiffVerdict::kPass);
  t = DiffThresholds{};
  t.include_z = true;
  DiffResult rz = reyes::compare(z1, z2, t);
  EXPECT_EQ(rz.verdict, DiffVerdict::kFail);
  EXPECT_EQ(rz.max_channel, "Z");
  EXPECT_EQ(reyes::compare(z1, rgba, t).verdict, DiffVerdict::kMismatch);
}

TEST(ImageMetrics, DifferenceImageAndErrorMap) {
  Image ref = flat(2, 1, 0.5f);
  Image test = ref;
  test.at(0, 0, 0) = 0.75f;
  test.at(1, 0, 2) = 0.25f;
  test.at(1, 0, 3) = 0.4f;
  Image d = reyes::abs_difference_image(test, ref, {"R", "G", "B", "A"});
  EXPECT_EQ(d.at(0, 0, 0), 0.25f);
  EXPECT_EQ(d.at(1, 0, 2), 0.25f);
  std::vector<float> m = reyes::max_abs_error_map(test, ref, {"R", "G", "B", "A"});
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], 0.25f);
  EXPECT_EQ(m[1], 0.25f);
}

TEST(Heatmap, RampAndNonFinite) {
  auto lo = reyes::inferno_color(0.0f), hi = reyes::inferno_color(1.0f);
  EXPECT_EQ(lo[0], 0);
  EXPECT_EQ(lo[2], 4);
  EXPECT_EQ(hi[0], 252);
  EXPECT_EQ(hi[1], 255);
  // Lightness grows monotonically along the ramp.
  double prev = -1;
  for (int i = 0; i <= 64; ++i) {
    auto c = reyes::inferno_color(float(i) / 64);
    double luma = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    EXPECT_GE(luma, prev - 0.5) << i;
    prev = luma;
  }
  std::vector<float> err = {0.0f, 0.5f, 2.0f, std::numeric_limits<float>::infinity()};
  EXPECT_EQ(reyes::heatmap_scale(err, 0.004f), 2.0f);
  auto rgb = reyes::error_heatmap_rgb(err, 2, 2, 1.0f);
  ASSERT_EQ(rgb.size(), 12u);
  EXPECT_EQ(rgb[6], hi[0]);  // clamped at the top
  EXPECT_EQ(rgb[9], 0);
  EXPECT_EQ(rgb[10], 255);  // non-finite: green
  EXPECT_NE(reyes::heatmap_legend(0.004f).find("0.004"), std::string::npos);

  Image a = flat(1, 1, 0.5f), b = flat(1, 1, 0.5f);
  b.at(0, 0, 0) = 0.5f + 1.0f / 32;  // x16 = 0.5
  auto x16 = reyes::diff_x16_rgb(a, b);
  EXPECT_EQ(x16[0], 188);
  EXPECT_EQ(x16[1], 0);
}

// ---- `reyes diff` through its CLI11 command -----------------------------------------------

namespace {

std::string write_image(const reyes::test::ScratchDir& dir, const std::string& name,
                        const Image& im) {
  std::string path = dir.file(name);
  reyes::write_exr(path, im);
  return path;
}

int run_diff(std::vector<std::string> args) {
  CLI::App app("reyes");
  reyes::Command cmd = reyes::add_diff_command(app);
  std::vector<std::string> argv_s = {"reyes", "diff"};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<const char*> argv;
  for (auto& s : argv_s) argv.push_back(s.c_str());
  app.parse(int(argv.size()), argv.data());
  EXPECT_TRUE(cmd.app->parsed());
  return cmd.run();
}

}  // namespace

TEST(DiffCommand, ExitStatuses) {
  const reyes::test::ScratchDir dir;
  Image ref = flat(8, 8, 0.5f);
  Image warn = ref, fail = ref;
  warn.at(3, 3, 0) = 0.503f;
  fail.at(5, 6, 1) = 0.6f;
  std::string r = write_image(dir, "ref.exr", ref);
  std::string w = write_image(dir, "warn.exr", warn);
  std::string f = write_image(dir, "fail.exr", fail);
  std::string small = write_image(dir, "small.exr", flat(4, 8, 0.5f));
  std::string rgb = write_image(dir, "rgb.exr", flat(8, 8, 0.5f, {"R", "G", "B"}));
  std::string text = dir.file("text.exr");
  std::ofstream(text) << "not an exr";

  EXPECT_EQ(run_diff({r, r, "--quiet"}), 0);
  EXPECT_EQ(run_diff({w, r, "--quiet"}), 1);
  EXPECT_EQ(run_diff({w, r, "--quiet", "--warnpercent", "5"}), 0);
  EXPECT_EQ(run_diff({f, r, "--quiet"}), 2);
  EXPECT_EQ(run_diff({f, r, "--quiet", "--fail", "0.2", "--warn", "0.2"}), 0);
  EXPECT_EQ(run_diff({f, r, "--quiet", "--failpercent", "5", "--warnpercent", "5"}), 0);
  EXPECT_EQ(
      run_diff({f, r, "--quiet", "--failpercent", "5", "--warnpercent", "5", "--hardfail", "0.05"}),
      2);
  EXPECT_EQ(run_diff({f, r, "--quiet", "--channels", "R,B,A"}), 0);
  EXPECT_EQ(run_diff({small, r, "--quiet"}), 3);
  EXPECT_EQ(run_diff({rgb, r, "--quiet"}), 3);
  EXPECT_EQ(run_diff({rgb, r, "--quiet", "--channels", "R,G,B"}), 0);
  EXPECT_EQ(run_diff({r, r, "--quiet", "--channels", "R,Q"}), 3);
  EXPECT_EQ(run_diff({dir.file("absent.exr"), r, "--quiet"}), kExitNoInput);
  EXPECT_EQ(run_diff({r, text, "--quiet"}), kExitBadInput);
  // Outputs follow the one rule of every command: parent directories are created; a place that
  // cannot hold a directory (below a regular file) is exit 73, a foreign extension exit 64.
  EXPECT_EQ(run_diff({r, r, "--quiet", "--out", dir.file("new/d.exr")}), 0);
  EXPECT_TRUE(fs::exists(dir.path() / "new" / "d.exr"));
  EXPECT_EQ(run_diff({r, r, "--quiet", "--out", (fs::path(text) / "d.exr").string()}),
            kExitCannotWrite);
  EXPECT_EQ(run_diff({r, r, "--quiet", "--out", dir.file("d.tif")}), reyes::kExitUsage);
  EXPECT_EQ(run_diff({r, r, "--quiet", "--hardfail", "inf"}), 0);
  EXPECT_THROW(run_diff({r, r, "--fail", "-1"}), CLI::ParseError);
}

TEST(DiffCommand, WritesDifferenceHeatmapAndJson) {
  const reyes::test::ScratchDir dir;
  Image ref = flat(8, 8, 0.5f);
  Image fail = ref;
  fail.at(5, 6, 1) = 0.6f;
  std::string r = write_image(dir, "ref2.exr", ref);
  std::string f = write_image(dir, "fail2.exr", fail);
  fs::path out = dir.file("d.exr"), heat = dir.file("d.png"), js = dir.file("d.json");
  testing::internal::CaptureStdout();
  int status =
      run_diff({f, r, "--out", out.string(), "--heatmap", heat.string(), "--json", js.string()});
  std::string text = testing::internal::GetCapturedStdout();
  EXPECT_EQ(status, 2);
  EXPECT_NE(text.find("FAIL"), std::string::npos) << text;
  EXPECT_NE(text.find("inferno"), std::string::npos) << text;
  EXPECT_NE(text.find("(5, 6)"), std::string::npos) << text;
  Image d = reyes::read_exr(out.string());
  EXPECT_NEAR(d.at(5, 6, 1), 0.1f, 1e-6f);
  EXPECT_EQ(d.at(0, 0, 0), 0.0f);
  EXPECT_TRUE(fs::file_size(heat) > 8);
  std::ifstream jf(js);
  nlohmann::json j = nlohmann::json::parse(jf);
  EXPECT_EQ(j["verdict"], "fail");
  EXPECT_EQ(j["exit_status"], 2);
  EXPECT_EQ(j["fail_pixels"], 1);
  EXPECT_EQ(j["max_abs_error"]["y"], 6);
  EXPECT_EQ(j["test_image"], f);
}

// 16x16 pixels of 32 normal samples (mean, sd 0.05) as moment channels; `biased_channel`
// (0..2, or -1 for none) gets 0.1 added to every sample.
Image moment_image(double mean, unsigned seed, int biased_channel = -1) {
  Image im(16, 16, {"R", "G", "B", "A"});
  reyes::add_moment_channels(im);
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(float(mean), 0.05f);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      for (int s = 0; s < 32; ++s) {
        float v[3] = {n(rng), n(rng), n(rng)};
        if (biased_channel >= 0) v[biased_channel] += 0.1f;
        reyes::add_sample_moments(im, x, y, v[0], v[1], v[2]);
      }
  return im;
}

TEST(DiffCommand, WelchMode) {
  const reyes::test::ScratchDir dir;
  auto moments = [](double mean, unsigned seed) { return moment_image(mean, seed); };
  std::string a = write_image(dir, "m_a.exr", moments(0.5, 1));
  std::string b = write_image(dir, "m_b.exr", moments(0.5, 2));
  Image planted = moments(0.5, 3);
  {  // one pixel much brighter
    reyes::MomentLayout l = reyes::MomentLayout::find(planted);
    planted.at(7, 7, l.sum[0]) += 32 * 0.3f;
    planted.at(7, 7, l.sumsq[0]) += 32 * (0.8f * 0.8f - 0.5f * 0.5f);
  }
  std::string c = write_image(dir, "m_c.exr", planted);
  std::string plain = write_image(dir, "m_plain.exr", flat(16, 16, 0.5f));
  EXPECT_EQ(run_diff({a, b, "--welch", "--quiet"}), 0);
  EXPECT_EQ(run_diff({c, b, "--welch", "--quiet"}), 2);
  EXPECT_EQ(run_diff({plain, b, "--welch", "--quiet"}), 3);
}

// Every channel `reyes diff` says it compares can fail on its own: an image differing from the
// reference in exactly one value of one channel (R, G, B, A; Z with --z) fails; a non-finite
// value in the test image fails; a missing channel or another size is not comparable; a
// truncated file is bad input.
TEST(DiffCommand, EachComparedChannelAndConditionCanFail) {
  const reyes::test::ScratchDir dir;
  const Image ref = flat(6, 5, 0.5f, {"R", "G", "B", "A", "Z"});
  const std::string r = write_image(dir, "ref.exr", ref);
  EXPECT_EQ(run_diff({r, r, "--quiet", "--z"}), 0);
  for (int c = 0; c < 5; ++c) {
    Image t = ref;
    t.at(4, 2, c) += 0.01f;
    const std::string p = write_image(dir, "t_" + ref.channels[size_t(c)] + ".exr", t);
    if (ref.channels[size_t(c)] == "Z") {
      EXPECT_EQ(run_diff({p, r, "--quiet"}), 0) << "Z is compared only with --z";
      EXPECT_EQ(run_diff({p, r, "--quiet", "--z"}), 2) << "Z";
    } else {
      EXPECT_EQ(run_diff({p, r, "--quiet"}), 2) << ref.channels[size_t(c)];
    }
  }
  for (float bad : {NAN, INFINITY}) {
    Image t = ref;
    t.at(1, 1, 2) = bad;
    EXPECT_EQ(run_diff({write_image(dir, "t_nonfinite.exr", t), r, "--quiet"}), 2) << bad;
    // A non-finite reference where the test is finite fails too.
    EXPECT_EQ(run_diff({r, write_image(dir, "r_nonfinite.exr", t), "--quiet"}), 2) << bad;
  }
  EXPECT_EQ(run_diff({write_image(dir, "no_a.exr", flat(6, 5, 0.5f, {"R", "G", "B", "Z"})), r,
                      "--quiet"}),
            3);
  EXPECT_EQ(run_diff({write_image(dir, "no_z.exr", flat(6, 5, 0.5f)), r, "--quiet", "--z"}), 3);
  EXPECT_EQ(
      run_diff({write_image(dir, "taller.exr", flat(6, 6, 0.5f, ref.channels)), r, "--quiet"}), 3);
  std::ifstream in(r, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir.file("cut.exr"), std::ios::binary)
      .write(bytes.data(), std::streamsize(bytes.size() / 2));
  EXPECT_EQ(run_diff({dir.file("cut.exr"), r, "--quiet"}), kExitBadInput);
}

// The Welch mode reads every moment channel: a bias in one channel's moments alone fails.
TEST(DiffCommand, WelchSeesEachMomentChannel) {
  const reyes::test::ScratchDir dir;
  auto moments = [](unsigned seed, int biased_channel) {
    return moment_image(0.5, seed, biased_channel);
  };
  const std::string base = write_image(dir, "base.exr", moments(1, -1));
  EXPECT_EQ(run_diff({write_image(dir, "same.exr", moments(2, -1)), base, "--welch", "--quiet"}),
            0);
  for (int c = 0; c < 3; ++c)
    EXPECT_EQ(run_diff({write_image(dir, "biased" + std::to_string(c) + ".exr", moments(3, c)),
                        base, "--welch", "--quiet"}),
              2)
        << "channel " << c;
}
