// Numerical extremes (docs/architecture.md, numerical extremes): in every case no crash, no NaN/Inf
// in the output, splitting terminates with bounded work, and float stays close to double.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>

#include "reyes/cpu/cpu_renderer.h"
#include "test_scenes.h"

namespace reyes {
namespace {

// One patch of camera-space control points in front of a perspective camera.
Scene perspective_with(const BezierPatch<double>& patch, int w = 64, int h = 48, int strata = 2,
                       int sides = 2) {
  Scene s = test::wavy_scene(w, h, strata);
  s.primitives.resize(1);
  s.primitives[0].patch = patch;
  s.primitives[0].sides = sides;
  return s;
}

BezierPatch<double> plane(Vec3d origin, Vec3d du, Vec3d dv) {
  BezierPatch<double> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) p.at(r, c) = origin + du * (c / 3.0) + dv * (r / 3.0);
  return p;
}

struct Checked {
  FrameOutput out;
  double max_float_double_diff = 0;
};

// Renders in float and double and checks the invariants every extreme case must keep.
Checked render_checked(const Scene& scene, uint64_t max_bound_tests = 2000000) {
  RenderSettings f;
  f.threads = 2;
  RenderSettings d = f;
  d.precision = Precision::kDouble;
  Checked c;
  c.out = render_cpu(scene, f);
  FrameOutput dbl = render_cpu(scene, d);
  for (const FrameOutput* o : {&c.out, &dbl}) {
    for (float v : o->image.data) EXPECT_TRUE(std::isfinite(v)) << "NaN/Inf in the image";
    EXPECT_LT(o->stats.bound_tests, max_bound_tests) << "splitting did not stay bounded";
  }
  for (size_t i = 0; i < c.out.image.data.size(); ++i) {
    if (i % 5 == 4) continue;  // Z: compared through the colour/alpha it selects
    c.max_float_double_diff = std::max<double>(c.max_float_double_diff,
                                               std::fabs(c.out.image.data[i] - dbl.image.data[i]));
  }
  return c;
}

TEST(Extremes, GeometryFarFromTheOrigin) {
  // 1e6 units off-axis, 1e7 deep: still on screen, float has ~1 unit of precision there.
  Scene s = perspective_with(plane({1e6, 1e6, 1e7}, {2e6, 0, 0}, {0, 2e6, 1e5}));
  Checked c = render_checked(s);
  EXPECT_GT(c.out.stats.samples_covered, 0u);
  EXPECT_LT(c.max_float_double_diff, 0.5);
}

TEST(Extremes, TinyPatch) {
  Scene s = perspective_with(plane({0, 0, 5}, {1e-7, 0, 0}, {0, 1e-7, 0}));
  Checked c = render_checked(s);
  EXPECT_EQ(c.out.stats.grids, 1u);  // diced at once: smaller than a micropolygon
}

TEST(Extremes, HugePatchMostlyOffScreen) {
  Scene s = perspective_with(plane({-1e6, -1e6, 3}, {2e6, 0, 0}, {0, 2e6, 0}));
  Checked c = render_checked(s);
  EXPECT_EQ(c.out.stats.samples_covered, c.out.stats.samples_total);  // fills the screen
  EXPECT_GT(c.out.stats.culled_frustum, 0u);
}

TEST(Extremes, FullyDegeneratePatchCoversNothing) {
  BezierPatch<double> p;
  for (auto& q : p.p) q = Vec3d(0.1, 0.2, 4);
  Checked c = render_checked(perspective_with(p));
  EXPECT_EQ(c.out.stats.samples_covered, 0u);
}

TEST(Extremes, CollapsedEdgesAndCusps) {
  BezierPatch<double> p = plane({-1, -1, 4}, {2, 0, 0}, {0, 2, 0});
  for (int c = 0; c < 4; ++c) p.at(0, c) = Vec3d(0, -1, 4);  // a whole edge to one point
  p.at(3, 3) = p.at(3, 2);                                   // a cusp at a corner
  Checked c = render_checked(perspective_with(p, 64, 48, 2, 2));
  EXPECT_GT(c.out.stats.samples_covered, 0u);
  EXPECT_LT(c.max_float_double_diff, 0.3);
}

TEST(Extremes, GrazingAngle) {
  // A plane seen almost edge-on: 0.05 degrees off the view direction.
  const double t = std::tan(0.05 * 3.14159265358979 / 180);
  Scene s = perspective_with(plane({-2, -0.2, 3}, {4, 0, 0}, {0, 0.2 + 20 * t, 20}));
  Checked c = render_checked(s);
  EXPECT_LT(c.max_float_double_diff, 0.5);
}

TEST(Extremes, PatchThroughTheEye) {
  // The camera sits on the surface: the eye-split limit must end the recursion.
  Scene s = perspective_with(plane({-5, -5, -5}, {10, 0, 0}, {0, 10, 10}));
  Checked c = render_checked(s);
  EXPECT_GT(c.out.stats.eye_splits, 0u);
}

TEST(Extremes, ShadingRateAtBothEnds) {
  for (float rate : {0.01f, 1000.0f}) {
    Scene s = test::wavy_scene(40, 30, 2);
    s.options.shading_rate = rate;
    Checked c = render_checked(s);
    EXPECT_GT(c.out.stats.samples_covered, 0u) << "rate " << rate;
    if (rate > 1) {
      EXPECT_LE(c.out.stats.grids, 4u);
    }
  }
}

TEST(Extremes, SamplesPerPixelAtBothEnds) {
  for (int strata : {1, 32}) {  // 1 and 1024 samples per pixel
    Scene s = test::wavy_scene(24, 16, strata);
    Checked c = render_checked(s);
    EXPECT_EQ(c.out.stats.samples_total, uint64_t(24 * 16 * strata * strata));
  }
}

TEST(Extremes, OneByOneImage) {
  Scene s = test::wavy_scene(1, 1, 4);
  Checked c = render_checked(s);
  EXPECT_EQ(c.out.image.width, 1);
  EXPECT_EQ(c.out.image.height, 1);
}

TEST(Extremes, VeryLargeImage) {
  Scene s = test::wavy_scene(4096, 2160, 1);
  RenderSettings f;
  FrameOutput out = render_cpu(s, f);
  EXPECT_EQ(out.image.width, 4096);
  EXPECT_GT(out.stats.samples_covered, 1000000u);
  for (size_t i = 0; i < out.image.data.size(); i += 7)
    ASSERT_TRUE(std::isfinite(out.image.data[i]));
}

}  // namespace
}  // namespace reyes
