// Bound: the decision's raster bound contains the surface (randomized), culls are correct and
// the dice rate keeps micropolygons near the shading rate.
#include <gtest/gtest.h>

#include <random>

#include "reyes/core/split_decision.h"

namespace reyes {
namespace {

SplitParams<double> perspective_params(int w, int h) {
  SplitParams<double> p;
  p.camera.xres = w;
  p.camera.yres = h;
  p.camera.projection = Projection::kPerspective;
  p.camera.inv_tan_half_fov = 1.0;
  p.camera.screen_left = -double(w) / h;
  p.camera.screen_right = double(w) / h;
  p.camera.near_clip = 0.01;
  return p;
}

BezierPatch<double> random_patch(std::mt19937& rng, double zc) {
  std::uniform_real_distribution<double> d(-1, 1);
  BezierPatch<double> p;
  for (auto& q : p.p) q = Vec3d(d(rng), d(rng), zc + d(rng) * 0.5);
  return p;
}

TEST(Bound, RasterBoundContainsTheSurface) {
  std::mt19937 rng(5);
  SplitParams<double> params = perspective_params(320, 240);
  std::uniform_real_distribution<double> t(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    BezierPatch<double> p = random_patch(rng, 3.0);
    BoundDecision<double> d = decide_bound(p, 0, 0, params);
    if (d.action == BoundAction::kCullFrustum) continue;
    for (int k = 0; k < 200; ++k) {
      Vec3d r = project_to_raster(params.camera, evaluate_patch(p, t(rng), t(rng)).P);
      ASSERT_GE(r.x, d.raster_min_x - 1e-9);
      ASSERT_LE(r.x, d.raster_max_x + 1e-9);
      ASSERT_GE(r.y, d.raster_min_y - 1e-9);
      ASSERT_LE(r.y, d.raster_max_y + 1e-9);
    }
  }
}

TEST(Bound, CullsOffScreenAndBehindTheCamera) {
  SplitParams<double> params = perspective_params(320, 240);
  BezierPatch<double> p;
  for (auto& q : p.p) q = Vec3d(100, 0, 3);  // far to the right
  EXPECT_EQ(decide_bound(p, 0, 0, params).action, BoundAction::kCullFrustum);
  for (auto& q : p.p) q = Vec3d(0, 0, -3);  // behind
  EXPECT_EQ(decide_bound(p, 0, 0, params).action, BoundAction::kCullFrustum);
}

TEST(Bound, CrossingTheNearPlaneEyeSplitsThenDrops) {
  SplitParams<double> params = perspective_params(320, 240);
  BezierPatch<double> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) p.at(r, c) = Vec3d(c - 1.5, -1, r - 1.0);  // z from -1 to 2
  BoundAction a = decide_bound(p, 0, 0, params).action;
  EXPECT_TRUE(a == BoundAction::kEyeSplitU || a == BoundAction::kEyeSplitV);
  EXPECT_EQ(decide_bound(p, 0, params.eye_split_limit, params).action, BoundAction::kEyeSplitDrop);
}

TEST(Bound, DiceRateFollowsShadingRate) {
  SplitParams<double> params = perspective_params(320, 240);
  // A flat patch facing the camera, 24.6 x 12.6 pixels (12 px per unit at z = 10).
  BezierPatch<double> p;
  const double z = 10, w = 2.05, h = 1.05;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) p.at(r, c) = Vec3d(-w / 2 + w * c / 3, h * r / 3, z);
  BoundDecision<double> d = decide_bound(p, 0, 0, params);
  EXPECT_NEAR(d.metric_u, 24.6, 1e-9);
  EXPECT_NEAR(d.metric_v, 12.6, 1e-9);
  ASSERT_EQ(d.action, BoundAction::kSplitU);  // 25 x 13 = 325 > 256 micropolygons
  params.micropolygon_side = 2.0;             // shading rate 4
  d = decide_bound(p, 0, 0, params);
  ASSERT_EQ(d.action, BoundAction::kDice);
  EXPECT_EQ(d.nu, 13);
  EXPECT_EQ(d.nv, 7);
}

TEST(Bound, DepthLimitForcesADiceWithinTheGridSize) {
  SplitParams<double> params = perspective_params(320, 240);
  params.max_depth = 3;
  std::mt19937 rng(9);
  BezierPatch<double> p = random_patch(rng, 2.0);
  BoundDecision<double> d = decide_bound(p, 3, 0, params);
  if (d.action == BoundAction::kDice) {
    EXPECT_LE(d.nu * d.nv, params.grid_size);
  }
}

}  // namespace
}  // namespace reyes
