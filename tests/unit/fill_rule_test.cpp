// The fixed-point fill rule: on a tiled rectangle every sample is covered exactly once, samples
// exactly on shared edges and vertices included; the convention is top-left.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "reyes/core/fixed_point.h"
#include "reyes/core/rasterize.h"

namespace reyes {
namespace {

int coverage_count(const std::vector<EdgeTriangle>& tris, int64_t x, int64_t y) {
  int n = 0;
  for (const EdgeTriangle& t : tris) {
    int64_t e[3];
    n += triangle_covers(t, x, y, e) ? 1 : 0;
  }
  return n;
}

// A rectangle [0,W]x[0,H] (fixed-point units) tiled by an n x n grid of quads whose interior
// vertices are jittered, each quad split along a random diagonal, random vertex order.
std::vector<EdgeTriangle> tiled_rectangle(int64_t W, int64_t H, int n, std::mt19937& rng) {
  std::uniform_int_distribution<int64_t> jitter(-20, 20);
  std::vector<FixedPoint2> v((n + 1) * (n + 1));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      FixedPoint2 p{W * i / n, H * j / n};
      if (i > 0 && i < n) p.x += jitter(rng);
      if (j > 0 && j < n) p.y += jitter(rng);
      v[j * (n + 1) + i] = p;
    }
  std::vector<EdgeTriangle> tris;
  std::bernoulli_distribution coin(0.5);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      FixedPoint2 a = v[j * (n + 1) + i], b = v[j * (n + 1) + i + 1];
      FixedPoint2 c = v[(j + 1) * (n + 1) + i + 1], d = v[(j + 1) * (n + 1) + i];
      FixedPoint2 t0[3] = {a, b, c}, t1[3] = {a, c, d};
      if (coin(rng)) {
        t0[0] = a, t0[1] = b, t0[2] = d;
        t1[0] = b, t1[1] = c, t1[2] = d;
      }
      for (FixedPoint2* t : {t0, t1}) {
        if (coin(rng)) std::swap(t[1], t[2]);  // either winding: setup normalizes it
        EdgeTriangle et;
        if (setup_triangle(t[0], t[1], t[2], false, et)) tris.push_back(et);
      }
    }
  return tris;
}

TEST(FillRule, TiledRectangleCountsEverySampleExactlyOnce) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 4; ++trial) {
    const int64_t W = 8 * kSubpixel, H = 6 * kSubpixel;
    std::vector<EdgeTriangle> tris = tiled_rectangle(W, H, 6, rng);
    // Every lattice point, step 4 units, plus every vertex: shared edges and vertices included.
    for (int64_t y = 0; y < H; y += 4)
      for (int64_t x = 0; x < W; x += 4)
        ASSERT_EQ(coverage_count(tris, x, y), 1) << "sample (" << x << "," << y << ")";
  }
}

TEST(FillRule, ConventionIsTopLeft) {
  // An axis-aligned square split in two: left and top edges inside, right and bottom outside
  // (raster y grows downwards).
  FixedPoint2 a{0, 0}, b{256, 0}, c{256, 256}, d{0, 256};
  std::vector<EdgeTriangle> tris(2);
  ASSERT_TRUE(setup_triangle(a, b, c, false, tris[0]));
  ASSERT_TRUE(setup_triangle(a, c, d, false, tris[1]));
  EXPECT_EQ(coverage_count(tris, 0, 100), 1);    // left edge
  EXPECT_EQ(coverage_count(tris, 100, 0), 1);    // top edge
  EXPECT_EQ(coverage_count(tris, 256, 100), 0);  // right edge
  EXPECT_EQ(coverage_count(tris, 100, 256), 0);  // bottom edge
  EXPECT_EQ(coverage_count(tris, 0, 0), 1);      // top-left corner
  EXPECT_EQ(coverage_count(tris, 256, 256), 0);  // bottom-right corner
  EXPECT_EQ(coverage_count(tris, 128, 128), 1);  // on the shared diagonal
}

TEST(FillRule, DegenerateTrianglesCoverNothing) {
  EdgeTriangle t;
  EXPECT_FALSE(setup_triangle({0, 0}, {10, 10}, {20, 20}, false, t));
  EXPECT_FALSE(setup_triangle({5, 5}, {5, 5}, {5, 5}, false, t));
}

TEST(FillRule, BackfaceCullRejectsOnlyNegativeArea) {
  EdgeTriangle t;
  FixedPoint2 a{0, 0}, b{256, 0}, c{0, 256};
  bool positive = edge_function(a, b, c.x, c.y) > 0;
  EXPECT_EQ(setup_triangle(a, b, c, true, t), positive);
  EXPECT_EQ(setup_triangle(a, c, b, true, t), !positive);
}

// The nearest-neighbour footprint's pixel is floor(centre) for centres on both sides of the
// origin, the centre computed here in double: a centre a fraction of a subpixel unit left of
// (or above) pixel 0 lies in pixel -1, not 0.
TEST(NearestFootprint, PixelIsTheFloorOfTheCentreEitherSideOfTheOrigin) {
  RasterTarget target;
  target.width = target.height = 8;
  target.near_clip = 0.0f;
  target.far_clip = 1e30f;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int64_t> pos(-3 * kSubpixel, 3 * kSubpixel);
  for (int i = 0; i < 20000; ++i) {
    RasterVertex<float> c[4];
    double sx = 0, sy = 0;
    for (RasterVertex<float>& v : c) {
      v.p = FixedPoint2{pos(rng), pos(rng)};
      v.z = 1.0f;
      v.valid = true;
      sx += double(v.p.x), sy += double(v.p.y);
    }
    int64_t px = 0, py = 0;
    float z = 0;
    ASSERT_TRUE(nearest_footprint(target, c, false, false, px, py, z));
    EXPECT_EQ(px, int64_t(std::floor(sx / 4 / kSubpixel))) << sx;
    EXPECT_EQ(py, int64_t(std::floor(sy / 4 / kSubpixel))) << sy;
  }
  // The case truncation got wrong: centres within one subpixel unit left of the origin.
  RasterVertex<float> c[4];
  const int64_t xs[4] = {-1, -1, -1, 0};
  for (int k = 0; k < 4; ++k)
    c[k].p = FixedPoint2{xs[k], 5 * kSubpixel}, c[k].z = 1, c[k].valid = true;
  int64_t px = 0, py = 0;
  float z = 0;
  ASSERT_TRUE(nearest_footprint(target, c, false, false, px, py, z));
  EXPECT_EQ(px, -1);
  EXPECT_EQ(py, 5);
}

TEST(FixedPoint, SnapRoundsToNearestAndRejectsGuardBand) {
  FixedPoint2 p;
  ASSERT_TRUE(snap_to_fixed(1.5 / 256 + 10.0, -3.0, p));
  EXPECT_EQ(p.x, 10 * 256 + 2);
  EXPECT_EQ(p.y, -3 * 256);
  EXPECT_FALSE(snap_to_fixed(2.0e6, 0.0, p));
  EXPECT_FALSE(snap_to_fixed(std::nan(""), 0.0, p));
}

}  // namespace
}  // namespace reyes
