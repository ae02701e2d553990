// The reference pipeline end to end on scenes built in code: analytic coverage, determinism
// across thread counts, eye-split termination, float-vs-double drift.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "reyes/cpu/cpu_renderer.h"
#include "reyes/frame/frame_setup.h"
#include "test_scenes.h"

namespace reyes {
namespace {

RenderSettings keep_everything(int threads) {
  RenderSettings s;
  s.threads = threads;
  s.keep_stage_data = true;
  return s;
}

TEST(Pipeline, FlatPatchCoversExactlyTheSamplesInsideIt) {
  // Raster rectangle [10.3, 50.7) x [7.6, 40.2): the vertices snap to 1/256 px, and with the
  // top-left rule a sample is covered iff left <= x < right and top <= y < bottom.
  const int W = 64, H = 48;
  Scene scene = test::orthographic_raster_scene(W, H, 4);
  Primitive prim;
  prim.material = 1;
  prim.patch = test::flat_patch(10.3, H - 40.2, 50.7, H - 7.6, 5.0);
  scene.primitives.push_back(prim);
  FrameOutput out = render_cpu(scene, keep_everything(2));
  auto fx = [](double v) { return int64_t(std::floor(v * kSubpixel + 0.5)); };
  const int64_t left = fx(10.3), right = fx(50.7), top = fx(7.6), bottom = fx(40.2);
  const SamplerParams sp = sampler_for(scene, keep_everything(2));
  uint64_t expected_covered = 0;
  for (int py = 0; py < H; ++py)
    for (int px = 0; px < W; ++px)
      for (int s = 0; s < sp.spp(); ++s) {
        SampleRecord r = make_sample(sp, px, py, s);
        bool inside = r.x >= left && r.x < right && r.y >= top && r.y < bottom;
        expected_covered += inside;
        const SampleDumpRecord& d = out.stages.samples[size_t((py * W + px) * sp.spp() + s)];
        ASSERT_EQ(d.key != kEmptyKey, inside) << "pixel " << px << "," << py << " sample " << s;
      }
  EXPECT_EQ(out.stats.samples_covered, expected_covered);
  EXPECT_GT(expected_covered, 0u);
}

TEST(Pipeline, SharedEdgeBetweenPatchesHasNoCracksOrDoubleCoverage) {
  const int W = 64, H = 64;
  Scene scene = test::orthographic_raster_scene(W, H, 4);
  Primitive a, b;
  a.material = b.material = 1;
  a.patch = test::flat_patch(8.2, 8.1, 31.37, 55.9, 5.0);
  b.patch = test::flat_patch(31.37, 8.1, 56.6, 55.9, 5.0);
  scene.primitives = {a, b};
  FrameOutput out = render_cpu(scene, keep_everything(2));
  // Every sample of the union is covered once: the union is the rectangle, so coverage equals
  // the samples inside it (no holes along x = 31.37), and each sample has one winner.
  uint64_t inside = 0;
  const SamplerParams sp = sampler_for(scene, keep_everything(2));
  auto fx = [](double v) { return int64_t(std::floor(v * kSubpixel + 0.5)); };
  for (int py = 0; py < H; ++py)
    for (int px = 0; px < W; ++px)
      for (int s = 0; s < sp.spp(); ++s) {
        SampleRecord r = make_sample(sp, px, py, s);
        inside += r.x >= fx(8.2) && r.x < fx(56.6) && r.y >= fx(H - 55.9) && r.y < fx(H - 8.1);
      }
  EXPECT_EQ(out.stats.samples_covered, inside);
}

TEST(Pipeline, BitIdenticalForAnyThreadCount) {
  Scene scene = test::wavy_scene(96, 72, 3);
  FrameOutput one = render_cpu(scene, keep_everything(1));
  FrameOutput two = render_cpu(scene, keep_everything(2));
  FrameOutput four = render_cpu(scene, keep_everything(4));
  ASSERT_GT(one.stats.grids, 4u);
  ASSERT_EQ(one.image.data.size(), two.image.data.size());
  EXPECT_EQ(0, std::memcmp(one.image.data.data(), two.image.data.data(),
                           one.image.data.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(one.image.data.data(), four.image.data.data(),
                           one.image.data.size() * sizeof(float)));
  ASSERT_EQ(one.stages.samples.size(), four.stages.samples.size());
  EXPECT_EQ(0, std::memcmp(one.stages.samples.data(), four.stages.samples.data(),
                           one.stages.samples.size() * sizeof(SampleDumpRecord)));
  EXPECT_EQ(one.stages.P, four.stages.P);
}

TEST(Pipeline, EyeSplitTerminatesAndCountsDrops) {
  Scene scene = test::wavy_scene(64, 48, 2);
  Primitive ground;
  ground.material = 1;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      ground.patch.at(r, c) = Vec3d(-20 + 40.0 * c / 3, -1.0, -10 + 40.0 * r / 3);  // z -10..30
  scene.primitives = {ground};
  FrameOutput out = render_cpu(scene, keep_everything(2));
  EXPECT_GT(out.stats.eye_splits, 0u);
  EXPECT_GT(out.stats.eye_split_dropped, 0u);
  EXPECT_GT(out.stats.samples_covered, 0u);
  EXPECT_LT(out.stats.bound_tests, 200000u);
  for (float v : out.image.data) ASSERT_TRUE(std::isfinite(v) || v == 3.40282347e38f);
}

TEST(Pipeline, FloatAndDoubleImagesDifferByABoundedAmount) {
  Scene scene = test::wavy_scene(96, 72, 3);
  RenderSettings f = keep_everything(2), d = keep_everything(2);
  d.precision = Precision::kDouble;
  FrameOutput a = render_cpu(scene, f), b = render_cpu(scene, d);
  ASSERT_EQ(a.image.data.size(), b.image.data.size());
  double max_diff = 0, sum = 0;
  size_t n = 0;
  for (int y = 0; y < a.image.height; ++y)
    for (int x = 0; x < a.image.width; ++x)
      for (int c = 0; c < 4; ++c, ++n) {
        double e = std::fabs(a.image.at(x, y, c) - b.image.at(x, y, c));
        max_diff = std::max(max_diff, e);
        sum += e;
      }
  // Single-sample flips along silhouettes move a pixel by at most 1/spp * max filter weight;
  // everywhere else the difference is float rounding.
  EXPECT_LT(max_diff, 0.2);
  EXPECT_LT(sum / double(n), 1e-3);
  EXPECT_EQ(a.stats.grids, b.stats.grids);
}

TEST(Pipeline, SidesOneCullsBackfacingGrids) {
  const int W = 32, H = 32;
  Scene scene = test::orthographic_raster_scene(W, H, 2);
  Primitive p;
  p.material = 1;
  p.sides = 1;
  p.patch = test::flat_patch(4, 4, 28, 28, 5.0);
  scene.primitives = {p};
  FrameOutput front = render_cpu(scene, keep_everything(1));
  scene.primitives[0].flip_normal = true;
  FrameOutput back = render_cpu(scene, keep_everything(1));
  // One orientation faces the camera and is drawn; the other is culled grid by grid.
  const FrameOutput& seen = front.stats.samples_covered > 0 ? front : back;
  const FrameOutput& culled = front.stats.samples_covered > 0 ? back : front;
  EXPECT_GT(seen.stats.samples_covered, 0u);
  EXPECT_EQ(seen.stats.culled_backface, 0u);
  EXPECT_EQ(culled.stats.samples_covered, 0u);
  EXPECT_EQ(culled.stats.culled_backface, seen.stats.grids);
  EXPECT_EQ(culled.stats.grids, 0u);
}

}  // namespace
}  // namespace reyes
