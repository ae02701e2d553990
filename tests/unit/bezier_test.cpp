// Bezier evaluation and de Casteljau splitting against analytic answers.
#include "reyes/core/bezier.h"

#include <gtest/gtest.h>

#include <random>

namespace reyes {
namespace {

// Control points of P(u,v) = (u, v, u*v): a degree-elevated bilinear, so exact.
BezierPatch<double> saddle() {
  BezierPatch<double> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) p.at(r, c) = Vec3d(c / 3.0, r / 3.0, (c / 3.0) * (r / 3.0));
  return p;
}

BezierPatch<double> random_patch(std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-10, 10);
  BezierPatch<double> p;
  for (auto& q : p.p) q = Vec3d(d(rng), d(rng), d(rng));
  return p;
}

TEST(Bezier, SaddleMatchesAnalyticPositionAndDerivatives) {
  BezierPatch<double> p = saddle();
  for (double u : {0.0, 0.25, 0.5, 0.9, 1.0})
    for (double v : {0.0, 0.1, 0.5, 0.75, 1.0}) {
      PatchSample<double> s = evaluate_patch(p, u, v);
      EXPECT_NEAR(s.P.x, u, 1e-14);
      EXPECT_NEAR(s.P.y, v, 1e-14);
      EXPECT_NEAR(s.P.z, u * v, 1e-14);
      EXPECT_NEAR(s.dPdu.x, 1.0, 1e-13);
      EXPECT_NEAR(s.dPdu.z, v, 1e-13);
      EXPECT_NEAR(s.dPdv.y, 1.0, 1e-13);
      EXPECT_NEAR(s.dPdv.z, u, 1e-13);
    }
}

TEST(Bezier, CubicInUHasDerivativeThreeUSquared) {
  // z = u^3: Bernstein coefficients (0, 0, 0, 1) along u.
  BezierPatch<double> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) p.at(r, c) = Vec3d(0, 0, c == 3 ? 1.0 : 0.0);
  for (double u = 0; u <= 1.0; u += 0.125) {
    PatchSample<double> s = evaluate_patch(p, u, 0.3);
    EXPECT_NEAR(s.P.z, u * u * u, 1e-14);
    EXPECT_NEAR(s.dPdu.z, 3 * u * u, 1e-13);
    EXPECT_NEAR(s.dPdv.z, 0.0, 1e-13);
  }
}

TEST(Bezier, DeCasteljauHalvesReproduceTheParent) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> t(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    BezierPatch<double> p = random_patch(rng);
    for (bool in_u : {true, false}) {
      BezierPatch<double> lo, hi;
      split_patch(p, in_u, lo, hi);
      for (int k = 0; k < 20; ++k) {
        double s = t(rng), w = t(rng);
        Vec3d a = evaluate_patch(lo, s, w).P, b = evaluate_patch(hi, s, w).P;
        Vec3d pa = in_u ? evaluate_patch(p, s * 0.5, w).P : evaluate_patch(p, s, w * 0.5).P;
        Vec3d pb =
            in_u ? evaluate_patch(p, 0.5 + s * 0.5, w).P : evaluate_patch(p, s, 0.5 + w * 0.5).P;
        EXPECT_NEAR(length(a - pa), 0.0, 1e-12);
        EXPECT_NEAR(length(b - pb), 0.0, 1e-12);
      }
    }
  }
}

TEST(Bezier, HalvesShareTheirSeamExactly) {
  std::mt19937 rng(2);
  BezierPatch<float> p = convert_patch<float>(random_patch(rng));
  BezierPatch<float> lo, hi;
  split_patch(p, true, lo, hi);
  for (int r = 0; r < 4; ++r) EXPECT_EQ(lo.at(r, 3), hi.at(r, 0));
}

TEST(Bezier, NormalOfCollapsedEdgeIsStillDefined) {
  // The teapot's lid: a whole row collapses to one point, so dPdu vanishes there.
  BezierPatch<double> p = saddle();
  for (int c = 0; c < 4; ++c) p.at(0, c) = Vec3d(0.5, 0, 0);
  PatchSample<double> s = evaluate_patch(p, 0.3, 0.0);
  EXPECT_NEAR(length(s.dPdu), 0.0, 1e-14);
  Vec3d n = patch_normal(p, s, 0.3, 0.0);
  EXPECT_GT(length(n), 0.0);
  EXPECT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
}

}  // namespace
}  // namespace reyes
