// Bucket rows (reference/cpu/src/bucket_rows.cpp): a frame sampled and filtered row by row is
// byte-identical to the whole-frame sampler (which a render keeping its stage data still uses),
// with the same sample counts, for every fixture, static and moving (each time/lens strategy),
// row heights that do and do not divide the frame, filters that reach several rows, moments
// and the nearest rasterizer.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <tuple>

#include "render_cli.h"
#include "reyes/cpu/cpu_renderer.h"

namespace reyes {
namespace {

Scene fixture_scene(const std::string& name, const std::string& resolution) {
  RenderCliOptions o;
  o.quiet = true;
  o.resolution = resolution;
  o.spp = 4;
  return load_scene(std::string(REYES_FIXTURES_DIR) + "/" + name + ".rib", o);
}

void expect_same_frame(const Scene& scene, RenderSettings s, const std::string& what) {
  SCOPED_TRACE(what);
  s.keep_stage_data = true;  // the whole-frame sampler
  const FrameOutput whole = render_cpu(scene, s);
  s.keep_stage_data = false;  // bucket rows
  const FrameOutput rows = render_cpu(scene, s);
  ASSERT_EQ(rows.image.channels, whole.image.channels);
  ASSERT_EQ(rows.image.data.size(), whole.image.data.size());
  size_t differ = 0;
  for (size_t i = 0; i < whole.image.data.size(); ++i)
    differ += std::memcmp(&rows.image.data[i], &whole.image.data[i], sizeof(float)) != 0;
  EXPECT_EQ(differ, 0u) << "values differ in bits";
  EXPECT_EQ(rows.stats.samples_tested, whole.stats.samples_tested);
  EXPECT_EQ(rows.stats.samples_hit, whole.stats.samples_hit);
  EXPECT_EQ(rows.stats.samples_covered, whole.stats.samples_covered);
  EXPECT_EQ(rows.stats.samples_total, whole.stats.samples_total);
  EXPECT_EQ(rows.stats.micropolygons_outside_guard_band,
            whole.stats.micropolygons_outside_guard_band);
}

using Case = std::tuple<std::string, int>;
class BucketRows : public ::testing::TestWithParam<Case> {};

TEST_P(BucketRows, ImageAndCountsEqualTheWholeFrameSampler) {
  const auto& [name, row_height] = GetParam();
  Scene scene = fixture_scene(name, "160x120");
  scene.options.bucket_size[1] = row_height;
  expect_same_frame(scene, RenderSettings{}, name + " rows of " + std::to_string(row_height));
}

INSTANTIATE_TEST_SUITE_P(Fixtures, BucketRows,
                         ::testing::Combine(::testing::Values("flat_patch", "shared_edge", "sphere",
                                                              "eye_split", "bspline_mesh", "teapot",
                                                              "displaced_sphere", "heightmap_plane",
                                                              "torus"),
                                            ::testing::Values(1, 7, 16, 120, 4096)));

// Moving and defocused fixtures: each row's samples keep their frame times and lens positions
// (the random strategy's pattern made per row), and a grid is listed in every row its
// micropolygons' regions over the shutter and the lens reach.
using MovingCase = std::tuple<std::string, TimeLensStrategy, int>;
class MovingBucketRows : public ::testing::TestWithParam<MovingCase> {};

TEST_P(MovingBucketRows, ImageAndCountsEqualTheWholeFrameSampler) {
  const auto& [name, strategy, row_height] = GetParam();
  Scene scene = fixture_scene(name, "96x72");
  scene.options.bucket_size[1] = row_height;
  RenderSettings s;
  s.time_lens = strategy;
  s.repeat_tile = 3;
  expect_same_frame(
      scene, s, name + " " + time_lens_name(strategy) + " rows of " + std::to_string(row_height));
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, MovingBucketRows,
    ::testing::Combine(::testing::Values("mb_translate", "mb_spin", "mb_camera", "dof_row",
                                         "mbdof_teapot"),
                       ::testing::Values(TimeLensStrategy::kCoherent, TimeLensStrategy::kRandom,
                                         TimeLensStrategy::kRepetitive),
                       ::testing::Values(1, 7, 4096)));

TEST(BucketRowsWith, WideFiltersMomentsExposureAndTheNearestRasterizer) {
  Scene scene = fixture_scene("teapot", "200x150");
  // A gaussian 8 px wide reaches 4 rows up and down: rows of 1 and 3 keep several rows.
  for (int rows : {1, 3, 16}) {
    scene.options.bucket_size[1] = rows;
    scene.options.filter.type = FilterType::kGaussian;
    scene.options.filter.xwidth = scene.options.filter.ywidth = 8;
    RenderSettings s;
    s.moments = true;
    expect_same_frame(scene, s, "gaussian 8, moments, rows " + std::to_string(rows));
    scene.options.filter.type = FilterType::kCatmullRom;
    scene.options.filter.xwidth = scene.options.filter.ywidth = 4;
    scene.options.exposure_gain = 1.7f;
    scene.options.exposure_gamma = 2.2f;
    expect_same_frame(scene, RenderSettings{},
                      "catmull-rom 4, exposure, rows " + std::to_string(rows));
    RenderSettings nearest;
    nearest.rasterizer = Rasterizer::kNearest;
    expect_same_frame(scene, nearest, "nearest rasterizer, rows " + std::to_string(rows));
    scene.options.exposure_gain = scene.options.exposure_gamma = 1;
  }
}

TEST(BucketRowsWith, DoublePrecisionAndOneThread) {
  Scene scene = fixture_scene("sphere", "128x96");
  scene.options.bucket_size[1] = 5;
  RenderSettings s;
  s.precision = Precision::kDouble;
  expect_same_frame(scene, s, "double");
  RenderSettings one;
  one.threads = 1;
  expect_same_frame(scene, one, "one thread");
}

}  // namespace
}  // namespace reyes
