// Displacement (reyes/core/displacement.h) against answers computed here: the bump profile's
// defining properties, the bilinear height-map lookup by its own weights, the displaced
// position's distance and direction, the normal of a displaced grid against a plane's, the
// bound grown by the displacement, and crack-free siblings that still agree bit for bit once
// displaced.
#include "reyes/core/displacement.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "reyes/core/dice.h"
#include "reyes/core/split_item.h"

namespace reyes {
namespace {

Displacement bumps(float amplitude, float frequency) {
  Displacement d;
  d.type = DisplacementType::kBumps;
  d.amplitude = amplitude;
  d.frequency = frequency;
  d.bound = amplitude;
  return d;
}

TEST(Displacement, BumpProfileVanishesAtIntegersPeaksHalfwayAndRepeats) {
  for (float x : {-3.0f, -1.0f, 0.0f, 1.0f, 2.0f, 7.0f}) EXPECT_EQ(bump_profile(x), 0.0f) << x;
  for (float x : {-2.5f, 0.5f, 1.5f, 4.5f}) EXPECT_EQ(bump_profile(x), 1.0f) << x;
  for (float x = 0.01f; x < 1.0f; x += 0.07f) {
    EXPECT_GT(bump_profile(x), 0.0f);
    EXPECT_LE(bump_profile(x), 1.0f);
    EXPECT_NEAR(bump_profile(x), bump_profile(1.0f - x), 1e-6f) << "symmetric about 1/2";
    EXPECT_NEAR(bump_profile(x), bump_profile(x + 3.0f), 1e-5f) << "period 1";
  }
  // Smooth across the integers: the slope there is 0 (the next point rises quadratically).
  const float h = 1e-4f;
  EXPECT_LT(bump_profile(h) / h, 1e-2f);
}

TEST(Displacement, HeightMapLookupIsBilinearBetweenTexelCentres) {
  // A 4 x 3 map with distinct texels.
  const int w = 4, h = 3;
  std::vector<float> texels(w * h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) texels[size_t(j * w + i)] = float(10 * j + i * i);
  auto texel = [&](int i, int j) { return texels[size_t(j * w + i)]; };
  // At texel centres: the texel.
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      EXPECT_EQ(height_map_lookup(texels.data(), w, h, (i + 0.5f) / w, (j + 0.5f) / h),
                texel(i, j));
  // Between centres (1,0), (2,0), (1,1), (2,1) at fractions (0.25, 0.75): the weighted sum.
  const float s = (1.5f + 0.25f) / w, t = (0.5f + 0.75f) / h;
  const float expect = 0.75f * 0.25f * texel(1, 0) + 0.25f * 0.25f * texel(2, 0) +
                       0.75f * 0.75f * texel(1, 1) + 0.25f * 0.75f * texel(2, 1);
  EXPECT_NEAR(height_map_lookup(texels.data(), w, h, s, t), expect, 1e-5f);
  // Outside the centres the borders clamp.
  EXPECT_EQ(height_map_lookup(texels.data(), w, h, 0.0f, 0.0f), texel(0, 0));
  EXPECT_EQ(height_map_lookup(texels.data(), w, h, 1.0f, 1.0f), texel(w - 1, h - 1));
  EXPECT_EQ(height_map_lookup(texels.data(), w, h, -5.0f, 7.0f), texel(0, h - 1));
}

TEST(Displacement, AmountFollowsTheShaderAtTheTextureCoordinates) {
  Displacement d = bumps(0.25f, 4);
  DisplacementRef ref{&d, nullptr};
  EXPECT_EQ(displacement_amount(ref, 0.125f, 0.125f), 0.25f);  // 4 s = 0.5: both bumps peak
  EXPECT_EQ(displacement_amount(ref, 0.125f, 0.375f), 0.25f);
  for (float e : {0.0f, 0.25f, 0.5f, 1.0f}) {  // every primitive boundary and cell border
    EXPECT_EQ(displacement_amount(ref, e, 0.3f), 0.0f) << e;
    EXPECT_EQ(displacement_amount(ref, 0.3f, e), 0.0f) << e;
  }
  // (s, t) from the primitive's range, as the shading point: a PatchMesh cell [0.5, 0.75].
  d.s_range[0] = 0.5f, d.s_range[1] = 0.75f;
  EXPECT_EQ(displacement_amount(ref, 0.5f, 0.125f), 0.25f);  // s = 0.625: 4 s = 2.5

  Displacement m;
  m.type = DisplacementType::kHeightMap;
  m.Km = 2;
  const float map[8] = {0, 1, 0, 0, 0, 0, 3, 5};  // after 4 texels of another map
  m.map_offset = 4, m.map_width = 2, m.map_height = 2;
  DisplacementRef mref{&m, map};
  EXPECT_EQ(displacement_amount(mref, 0.25f, 0.75f), 2 * 3.0f);  // texel (0, 1)
  EXPECT_EQ(displacement_amount(mref, 0.75f, 0.75f), 2 * 5.0f);
}

TEST(Displacement, MovesAlongTheUnitNormalByTheScaledAmount) {
  Displacement d = bumps(1, 1);
  d.to_camera = 3;  // e.g. Scale 3 3 3
  DisplacementRef ref{&d, nullptr};
  const Vec3<double> P(1, 2, 3), N(0, 0, -7);
  double moved;
  const Vec3<double> Q = displace_along(ref, P, N, 0.5f, moved);
  EXPECT_DOUBLE_EQ(moved, 1.5);
  EXPECT_DOUBLE_EQ(Q.x, 1);
  EXPECT_DOUBLE_EQ(Q.y, 2);
  EXPECT_DOUBLE_EQ(Q.z, 1.5);
  // A vanishing normal (a collapsed patch corner) leaves the point alone.
  const Vec3<double> R = displace_along(ref, P, Vec3<double>(0, 0, 0), 0.5f, moved);
  EXPECT_EQ(R.z, 3);
  d.bound = 3;  // e.g. displacementbound 1 in the object space of Scale 3 3 3
  EXPECT_FALSE(outside_displacement_bound(ref, 3.0f));
  EXPECT_FALSE(outside_displacement_bound(ref, -3.0f));
  d.bound = 1;
  EXPECT_TRUE(outside_displacement_bound(ref, 1.5f));
  EXPECT_TRUE(outside_displacement_bound(ref, -1.5f));
}

TEST(Displacement, GridNormalOfATiltedPlaneIsThePlanesNormal) {
  // Vertices of the plane z = 0.3 x - 0.2 y + 5 on an irregular grid: central and one-sided
  // differences both lie in the plane, so the normal is (-0.3, 0.2, 1) up to scale.
  const int nu = 5, nv = 4;
  std::vector<Vec3<double>> P;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const double x = i + 0.1 * j * j, y = 0.7 * j + 0.05 * i;
      P.emplace_back(x, y, 0.3 * x - 0.2 * y + 5);
    }
  auto load = [&](int i, int j) { return P[size_t(j * (nu + 1) + i)]; };
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const Vec3<double> n = normalize_or(
          displaced_grid_normal(load, nu, nv, i, j, false, Vec3<double>(9, 9, 9)), Vec3<double>());
      const Vec3<double> expect = normalize_or(Vec3<double>(-0.3, 0.2, 1), Vec3<double>());
      EXPECT_NEAR(n.x, expect.x, 1e-12);
      EXPECT_NEAR(n.y, expect.y, 1e-12);
      EXPECT_NEAR(n.z, expect.z, 1e-12);
      const Vec3<double> f = displaced_grid_normal(load, nu, nv, i, j, true, Vec3<double>());
      EXPECT_LT(dot(f, expect), 0) << "flip orients it the other way";
    }
  // All points equal (a collapsed grid): the fallback.
  auto same = [](int, int) { return Vec3<double>(1, 1, 1); };
  const Vec3<double> fb = displaced_grid_normal(same, 2, 2, 1, 1, false, Vec3<double>(0, 0, 2));
  EXPECT_EQ(fb.z, 2);
}

SplitParams<float> camera_params() {
  SplitParams<float> p;
  p.camera.projection = Projection::kPerspective;
  p.camera.xres = p.camera.yres = 256;
  p.camera.screen_left = p.camera.screen_bottom = -1;
  p.camera.screen_right = p.camera.screen_top = 1;
  p.camera.inv_tan_half_fov = 1.0f / std::tan(0.5f * 0.7853982f);
  p.camera.near_clip = 0.01f;
  p.camera.far_clip = 1e30f;
  return p;
}

BezierPatch<float> plane_patch(float x0, float y0, float size, float z) {
  BezierPatch<float> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) p.at(r, c) = Vec3<float>(x0 + size * c / 3, y0 + size * r / 3, z);
  return p;
}

TEST(Displacement, BoundGrowsByTheDisplacementBound) {
  const SplitParams<float> params = camera_params();
  // A small plane just right of the view at depth 10 (the view spans x in [-4.14, 4.14]).
  const BezierPatch<float> p = plane_patch(4.6f, -0.2f, 0.4f, 10);
  EXPECT_EQ(decide_bound_keys<1>(&p, 0, 0, params).action, BoundAction::kCullFrustum);
  EXPECT_EQ(decide_bound_keys<1>(&p, 0, 0, params, nullptr, 0.1f).action, BoundAction::kCullFrustum)
      << "too small a bound to reach the view";
  const BoundDecision<float> d = decide_bound_keys<1>(&p, 0, 0, params, nullptr, 1.0f);
  EXPECT_NE(d.action, BoundAction::kCullFrustum) << "a point 1 unit to the left is visible";
  // The raster bound contains every point within the bound of the hull: here 1 unit left at
  // the near depth 9, x = 3.6, raster 128 + 128 * 3.6 / (9 tan(22.5 deg)) = 251.6.
  EXPECT_LE(d.raster_min_x, 128 + 128 * 3.6f / (9 * std::tan(0.3926991f)) + 1e-3f);
  // A displacement bound reaching the eye plane eye-splits.
  const BezierPatch<float> nearby = plane_patch(-0.1f, -0.1f, 0.2f, 0.5f);
  auto eye_split = [](BoundAction a) {
    return a == BoundAction::kEyeSplitU || a == BoundAction::kEyeSplitV;
  };
  EXPECT_FALSE(eye_split(decide_bound_keys<1>(&nearby, 0, 0, params).action));
  EXPECT_TRUE(eye_split(decide_bound_keys<1>(&nearby, 0, 0, params, nullptr, 0.6f).action));
}

// Bits of a position, so "the same" means bit for bit.
bool same_bits(const Vec3<float>& a, const Vec3<float>& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(Displacement, CrackFreeSiblingsAgreeOnTheirDisplacedSeam) {
  const SplitParams<float> params = camera_params();
  BezierPatch<float> root;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      root.at(r, c) = Vec3<float>(-1.0f + c * 0.7f, -1.0f + r * 0.65f,
                                  6.0f + 0.4f * std::sin(float(r * 4 + c)));
  Displacement d = bumps(0.3f, 3);
  DisplacementRef ref{&d, nullptr};
  PatchItem<float, 1> item = root_work_item<1>(&root, 0, params);
  PatchItem<float, 1> lo, hi;
  split_work_item(item, BoundAction::kSplitU, params, lo, hi);
  // Each child diced at its own (different) rate, at least its edges' segments; the shared
  // edge is lo's right, hi's left.
  auto segments = [](const PatchItem<float, 1>& it, int a, int b) {
    return std::max(edge_segments(it.edge_level[a]), edge_segments(it.edge_level[b]));
  };
  const int lo_nu = segments(lo, kEdgeBottom, kEdgeTop) + 3,
            lo_nv = segments(lo, kEdgeLeft, kEdgeRight) + 5,
            hi_nu = 2 * segments(hi, kEdgeBottom, kEdgeTop) + 1,
            hi_nv = 3 * segments(hi, kEdgeLeft, kEdgeRight);
  std::vector<Vec3<float>> left, right;
  for (int j = 0; j <= lo_nv; ++j)
    right.push_back(dice_vertex_crack_free(root, lo, lo_nu, lo_nv, lo_nu, j, false, ref).P);
  for (int j = 0; j <= hi_nv; ++j)
    left.push_back(dice_vertex_crack_free(root, hi, hi_nu, hi_nv, 0, j, false, ref).P);
  // Every vertex of each side is a vertex of the other (snapped to the edge's vertices).
  int displaced = 0;
  for (const Vec3<float>& a : right) {
    bool found = false;
    for (const Vec3<float>& b : left) found = found || same_bits(a, b);
    EXPECT_TRUE(found);
    const Vec3<float> undisplaced =
        dice_vertex_crack_free(root, lo, lo_nu, lo_nv, lo_nu, int(&a - right.data()), false).P;
    displaced += same_bits(a, undisplaced) ? 0 : 1;
  }
  for (const Vec3<float>& b : left) {
    bool found = false;
    for (const Vec3<float>& a : right) found = found || same_bits(a, b);
    EXPECT_TRUE(found);
  }
  EXPECT_GT(displaced, 0) << "the seam (u = 1/2, inside a bump cell of 3 per unit) moved";
  // The fault displacement must not have: each side displaced along its own leaf's normal.
  // The leaf's normal is the root's up to rounding, so the sides differ in the last bits.
  int differ = 0;
  for (int j = 0; j <= lo_nv; ++j) {
    const DicedVertex<float> a =
        dice_vertex(lo.keys[0], lo.u0, lo.u1, lo.v0, lo.v1, lo_nu, lo_nv, lo_nu, j, false, ref);
    const DicedVertex<float> b =
        dice_vertex_crack_free(root, lo, lo_nu, lo_nv, lo_nu, j, false, ref);
    differ += same_bits(a.P, b.P) ? 0 : 1;
  }
  EXPECT_GT(differ, 0) << "the leaf's own evaluation is not the edge's";
}

}  // namespace
}  // namespace reyes
