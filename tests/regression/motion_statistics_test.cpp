// Motion blur and depth of field on whole renders: the random and repetitive strategies agree
// statistically (per-pixel Welch test, Sidak-corrected) with a converged random render of 256
// samples per pixel and another seed; a planted bias in time is flagged; a zero-length shutter
// and an infinite f-stop give the static render's pixels exactly.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "render_cli.h"
#include "reyes/compare/welch_test.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {
namespace {

Scene fixture(const std::string& name, const std::string& res, int spp) {
  RenderCliOptions o;
  o.resolution = res;
  o.spp = spp;
  o.quiet = true;
  return load_scene(std::string(REYES_FIXTURES_DIR) + "/" + name + ".rib", o);
}

Image render_moments(const Scene& scene, TimeLensStrategy strategy, uint32_t seed) {
  RenderSettings s;
  s.time_lens = strategy;
  s.seed = seed;
  s.moments = true;
  return render_cpu(scene, s).image;
}

class MotionWelch : public ::testing::TestWithParam<std::string> {};

TEST_P(MotionWelch, RandomAndRepetitiveAgreeWithAConvergedRender) {
  const Image reference =
      render_moments(fixture(GetParam(), "56x56", 256), TimeLensStrategy::kRandom, 101);
  const Scene scene = fixture(GetParam(), "56x56", 64);
  for (TimeLensStrategy st : {TimeLensStrategy::kRandom, TimeLensStrategy::kRepetitive}) {
    const WelchResult r = welch_compare(render_moments(scene, st, 7), reference, WelchOptions{});
    SCOPED_TRACE(format_welch_summary(r, "test", "reference"));
    EXPECT_EQ(r.verdict, DiffVerdict::kPass);
    EXPECT_GT(r.tested_pixels, 300);
  }
}

INSTANTIATE_TEST_SUITE_P(Fixtures, MotionWelch,
                         ::testing::Values("mb_translate", "dof_row", "mbdof_teapot"));

// The statistics can fail: a render whose shutter closes early (the blur shortened by 20%) is
// biased along the whole smear.
TEST(MotionWelchFault, AShortenedShutterIsFlagged) {
  const Image reference =
      render_moments(fixture("mb_translate", "40x40", 256), TimeLensStrategy::kRandom, 101);
  Scene short_shutter = fixture("mb_translate", "40x40", 16);
  short_shutter.options.shutter_close = 0.8;
  const WelchResult r = welch_compare(render_moments(short_shutter, TimeLensStrategy::kRandom, 7),
                                      reference, WelchOptions{});
  SCOPED_TRACE(format_welch_summary(r, "test", "reference"));
  EXPECT_EQ(r.verdict, DiffVerdict::kFail);
}

void expect_same_pixels(const Image& a, const Image& b) {
  ASSERT_EQ(a.channels, b.channels);
  ASSERT_EQ(a.data.size(), b.data.size());
  EXPECT_EQ(std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)), 0);
}

Image render_rib(const std::string& text) {
  RenderSettings s;
  s.moments = true;
  return render_cpu(parse_rib_string(text, "inline.rib"), s).image;
}

const char* kScene = R"(Format 48 48 1
PixelSamples 3 3
Projection "perspective" "fov" [40]
%SHUTTER%
%LENS%
WorldBegin
  LightSource "distantlight" 1 "from" [0 0 0] "to" [0.3 -0.4 1]
  Surface "matte"
  AttributeBegin
    %MOTION%
    Patch "bicubic" "P" [-1 -1 4  -0.3 -1 5  0.3 -1 5  1 -1 4
                         -1 -0.3 5  -0.3 -0.3 3  0.3 -0.3 3  1 -0.3 5
                         -1 0.3 5  -0.3 0.3 3  0.3 0.3 3  1 0.3 5
                         -1 1 4  -0.3 1 5  0.3 1 5  1 1 4]
  AttributeEnd
WorldEnd
)";

std::string scene_with(const std::string& shutter, const std::string& lens,
                       const std::string& motion) {
  std::string s = kScene;
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"%SHUTTER%", shutter},
                                   {"%LENS%", lens},
                                   {"%MOTION%", motion}})
    s.replace(s.find(key), key.size(), value);
  return s;
}

TEST(MotionIdentity, ZeroLengthShutterIsTheStaticRender) {
  const std::string moving = "MotionBegin [0 1] Translate 0 0 0 Translate 0.5 0 0 MotionEnd";
  const Image stat = render_rib(scene_with("", "", "Translate 0 0 0"));
  expect_same_pixels(render_rib(scene_with("Shutter 0 0", "", moving)), stat);
  // At shutter open half way through the motion: the static render of that position.
  expect_same_pixels(render_rib(scene_with("Shutter 1 1", "", moving)),
                     render_rib(scene_with("", "", "Translate 0.5 0 0")));
  // And a shutter that is open does move it.
  const Image blurred = render_rib(scene_with("Shutter 0 1", "", moving));
  EXPECT_NE(std::memcmp(blurred.data.data(), stat.data.data(), stat.data.size() * 4), 0);
}

TEST(MotionIdentity, InfiniteFStopIsThePinholeRender) {
  const Image pinhole = render_rib(scene_with("", "", ""));
  expect_same_pixels(render_rib(scene_with("", "DepthOfField 1e38 0.5 3", "")), pinhole);
  expect_same_pixels(render_rib(scene_with("", "DepthOfField 2 0.5 3\nDepthOfField", "")), pinhole);
  const Image defocused = render_rib(scene_with("", "DepthOfField 0.8 0.5 3", ""));
  EXPECT_NE(std::memcmp(defocused.data.data(), pinhole.data.data(), pinhole.data.size() * 4), 0);
}

}  // namespace
}  // namespace reyes
