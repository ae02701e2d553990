// Motion blur and depth of field at the extremes, against closed-form answers: a square that
// crosses the whole screen (and beyond) in one shutter, a circle of confusion far larger than
// the image (f-stop 0.01), focus exactly at the object, focus at infinity. Each frame must stay
// finite, pass the moving oracle, test a bounded number of samples, and — with a box filter one
// pixel wide, so each pixel is the mean of its own samples — hold the time- and lens-averaged
// coverage the geometry predicts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "reyes/compare/oracle.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {
namespace {

constexpr int kRes = 64;
constexpr double kTanHalfFov = 0.36397023426620234;  // tan(20 degrees): fov 40
constexpr double kDepth = 5;                         // the square's distance from the eye
// Raster pixels per camera-space unit at the square's depth.
constexpr double kPixelsPerUnit = kRes / 2.0 / (kDepth * kTanHalfFov);

// A unit square (bilinear patch, x and y in [-0.5, 0.5]) at z = 5 facing the camera, `motion`
// around it (RIB requests inside the world, before the patch), `lens` before WorldBegin.
std::string square_scene(const std::string& lens, const std::string& motion) {
  return "Format 64 64 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nShutter 0 1\n"
         "Projection \"perspective\" \"fov\" [40]\n" +
         lens + "\nWorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n" + motion +
         "\nPatch \"bilinear\" \"P\" [-0.5 -0.5 0  0.5 -0.5 0  -0.5 0.5 0  0.5 0.5 0]\n"
         "WorldEnd\n";
}

FrameOutput render(const std::string& rib) {
  const Scene scene = parse_rib_string(rib, "extreme.rib");
  RenderSettings s;
  s.keep_stage_data = true;
  return render_cpu(scene, s);
}

double alpha_sum(const Image& im) {
  const int a = im.channel_index("A");
  double sum = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) sum += im.at(x, y, a);
  return sum;
}

// Every sample is tested at most once per micropolygon, whatever the strategy (the time slices of
// a moving frame partition each pixel's samples): the work is bounded even when a
// micropolygon's region covers the whole image. Prints what it cost, for the notes.
void expect_bounded(const char* what, const FrameOutput& f) {
  EXPECT_LE(f.stats.samples_tested, f.stats.micropolygons * f.stats.samples_total);
  std::printf(
      "[extreme] %s: %.0f ms, %llu micropolygons, %llu sample tests (%.1f per sample), "
      "efficiency %.2f%%, peak RSS %.0f MiB\n",
      what, f.stats.total_ms, (unsigned long long)f.stats.micropolygons,
      (unsigned long long)f.stats.samples_tested,
      double(f.stats.samples_tested) / double(f.stats.samples_total),
      100.0 * double(f.stats.samples_hit) / double(std::max<uint64_t>(1, f.stats.samples_tested)),
      double(f.stats.peak_rss_bytes) / (1 << 20));
}

void expect_finite_and_checked(const FrameOutput& f) {
  for (float v : f.image.data) ASSERT_TRUE(std::isfinite(v) || v == 3.40282347e38f);
  const OracleResult r = run_oracle(f.stages);
  SCOPED_TRACE(oracle_summary(r));
  ASSERT_TRUE(r.applicable);
  EXPECT_EQ(r.gated_mismatches(), 0u);
  EXPECT_EQ(r.illegal_winners, 0u);
}

// The square moves from x = -6 to x = +6 (12 units, 2.6 screen widths) during the shutter.
// Time-averaged visible area: the overlap width of the square [c, c+1] and the view
// [-h, h] (h = 5 tan 20) integrates over c to 1 x 2h, over a sweep of 12: (2h / 12) units^2.
TEST(MotionExtremes, ObjectCrossingTheWholeScreen) {
  const FrameOutput f = render(
      square_scene("", "MotionBegin [0 1]\nTranslate -5.5 0 0\nTranslate 6.5 0 0\nMotionEnd"));
  expect_finite_and_checked(f);
  const double expected = 2 * kDepth * kTanHalfFov / 12.0 * kPixelsPerUnit * kPixelsPerUnit;
  EXPECT_NEAR(alpha_sum(f.image), expected, 0.03 * expected);
  expect_bounded("square crossing 2.6 screen widths", f);
}

// Defocus conserves energy: a plane's image is its pinhole image convolved with the circle of
// confusion, so the alpha sum is the square's pinhole area while the blur stays on screen. f-stop
// 0.22 with focal length 1 focused at 10: lens radius 2.27, CoC radius R f |1/10 - 1/5| = 20 px.
TEST(MotionExtremes, LargeCircleOfConfusionConservesCoverage) {
  const FrameOutput f = render(square_scene("DepthOfField 0.22 1 10", ""));
  expect_finite_and_checked(f);
  const double expected = kPixelsPerUnit * kPixelsPerUnit;  // 1 unit^2
  EXPECT_NEAR(alpha_sum(f.image), expected, 0.03 * expected);
  expect_bounded("circle of confusion 20 px", f);
}

// f-stop 0.01: lens radius 50, a circle of confusion of ~440 px on a 64 px image. The frame
// must stay finite, checked and bounded; almost nothing lands on any one pixel.
TEST(MotionExtremes, HugeCircleOfConfusionStaysBounded) {
  const FrameOutput f = render(square_scene("DepthOfField 0.01 1 10", ""));
  expect_finite_and_checked(f);
  const double area = kPixelsPerUnit * kPixelsPerUnit;
  EXPECT_LT(alpha_sum(f.image), 0.1 * area);
  expect_bounded("circle of confusion 440 px (f-stop 0.01)", f);
}

// Focused exactly at the square's depth every lens position sees it where the pinhole does:
// the same coverage as without a lens (corners can differ by float rounding of the lens shift,
// far below the 1/256 px snap).
TEST(MotionExtremes, FocusAtTheObjectIsThePinholeImage) {
  const FrameOutput lens = render(square_scene("DepthOfField 2 1 5", ""));
  const FrameOutput pinhole = render(square_scene("", ""));
  expect_finite_and_checked(lens);
  const int a = lens.image.channel_index("A");
  int differ = 0;
  for (int y = 0; y < kRes; ++y)
    for (int x = 0; x < kRes; ++x) differ += lens.image.at(x, y, a) != pinhole.image.at(x, y, a);
  EXPECT_LE(differ, kRes * kRes / 100) << differ << " pixels differ";
}

// Focused at infinity (focal distance 1e30): the square at z = 5 has a circle of confusion of
// R x 87.9 px / 5 = 4.4 px (R = 0.25; 87.9 raster px per unit at depth 1); coverage is
// conserved as for any plane.
TEST(MotionExtremes, FocusAtInfinityBlursANearObject) {
  const FrameOutput f = render(square_scene("DepthOfField 2 1 1e30", ""));
  expect_finite_and_checked(f);
  const double expected = kPixelsPerUnit * kPixelsPerUnit;
  EXPECT_NEAR(alpha_sum(f.image), expected, 0.03 * expected);
  const FrameOutput pinhole = render(square_scene("", ""));
  EXPECT_NE(f.image.data, pinhole.image.data);  // it is blurred
}

}  // namespace
}  // namespace reyes
