// The rasterizer's per-sample weights, depth and key interpolation against closed forms. These
// pick corners, vertex values and motion keys by selection (corner_at, pick_of_three, the
// K-sized interpolate_keys) so the device keeps them in registers; a wrong pick shows here as
// weights that no longer reproduce the sample's position, or a path off the keys' polyline.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "reyes/core/fixed_point.h"
#include "reyes/core/motion.h"
#include "reyes/core/rasterize.h"

namespace reyes {
namespace {

// A quad around (cx, cy) in fixed point with one corner in each quadrant, at a random distance
// (so not always convex), in one winding or the other.
void random_quad(std::mt19937& rng, bool clockwise, RasterVertex<double> c[4]) {
  std::uniform_int_distribution<int64_t> r(3 * kSubpixel, 9 * kSubpixel);
  std::uniform_real_distribution<double> z(1.0, 10.0);
  const int64_t cx = 40 * kSubpixel, cy = 30 * kSubpixel;
  const int64_t dx[4] = {-1, 1, 1, -1}, dy[4] = {-1, -1, 1, 1};
  for (int q = 0; q < 4; ++q) {
    const int k = clockwise ? (4 - q) % 4 : q;
    c[q].p = FixedPoint2{cx + dx[k] * r(rng), cy + dy[k] * r(rng)};
    c[q].z = z(rng);
    c[q].valid = true;
  }
}

TEST(CornerSelection, WeightsReproduceTheSampleOnBothTrianglesAndWindings) {
  std::mt19937 rng(11);
  int covered = 0;
  for (int trial = 0; trial < 400; ++trial)
    for (bool flip : {false, true}) {
      RasterVertex<double> c[4];
      random_quad(rng, flip, c);
      std::uniform_int_distribution<int64_t> sx(28 * kSubpixel, 52 * kSubpixel);
      std::uniform_int_distribution<int64_t> sy(18 * kSubpixel, 42 * kSubpixel);
      for (int s = 0; s < 20; ++s) {
        const int64_t x = sx(rng), y = sy(rng);
        for (int tri = 0; tri < 2; ++tri) {
          int idx[3];
          triangle_corners(tri, flip, idx);
          EdgeTriangle t;
          if (!setup_triangle(corner_at(c, idx[0]).p, corner_at(c, idx[1]).p,
                              corner_at(c, idx[2]).p, false, t))
            continue;
          int64_t e[3];
          if (!triangle_covers(t, x, y, e)) continue;
          ++covered;
          double w[4];
          corner_weights(t, e, idx, w);
          // The corner outside this triangle has no weight; the others are barycentric.
          const int outside = tri == 0 ? 3 : 1;
          EXPECT_EQ(w[outside], 0.0);
          double sum = 0, px = 0, py = 0, z = 0;
          for (int q = 0; q < 4; ++q) {
            EXPECT_GE(w[q], 0.0);
            sum += w[q];
            px += w[q] * double(c[q].p.x);
            py += w[q] * double(c[q].p.y);
            z += w[q] * c[q].z;
          }
          EXPECT_NEAR(sum, 1.0, 1e-12);
          EXPECT_NEAR(px, double(x), 1e-9 * kSubpixel * 64);
          EXPECT_NEAR(py, double(y), 1e-9 * kSubpixel * 64);
          // interpolate() gives the same depth from the triangle's own three values.
          const double z3[3] = {c[idx[0]].z, c[idx[1]].z, c[idx[2]].z};
          EXPECT_NEAR(interpolate(t, e, z3), z, 1e-12 * 10.0);
        }
      }
    }
  EXPECT_GT(covered, 2000);  // the check ran on many covered samples
}

TEST(CornerSelection, CornerAtAndPickOfThreeReturnTheIndexedElement) {
  RasterVertex<float> c[4];
  for (int q = 0; q < 4; ++q) c[q] = RasterVertex<float>{FixedPoint2{q + 1, -q}, float(q), true};
  for (int q = 0; q < 4; ++q) {
    EXPECT_EQ(corner_at(c, q).p.x, q + 1);
    EXPECT_EQ(corner_at(c, q).z, float(q));
  }
  const int v[3] = {7, 8, 9};
  for (int i = 0; i < 3; ++i) EXPECT_EQ(pick_of_three(v, i), v[i]);
}

// The position at time t on the polyline through the keys, worked out here in double.
Vec3<double> polyline(const MotionKeys& m, const Vec3<double>* keys, double t) {
  if (t <= m.time[0]) return keys[0];
  if (t >= m.time[m.count - 1]) return keys[m.count - 1];
  for (int i = 0; i + 1 < m.count; ++i)
    if (t < m.time[i + 1]) {
      const double a = (t - m.time[i]) / (m.time[i + 1] - m.time[i]);
      return keys[i] + (keys[i + 1] - keys[i]) * a;
    }
  return keys[m.count - 1];
}

template <int K>
void check_path(const MotionKeys& m) {
  Vec3<float> keys[K];
  Vec3<double> exact[K];
  for (int k = 0; k < K; ++k) {
    // Distinct keys up to m.count, the last repeated after it (as frames fill their slots).
    const int j = k < m.count ? k : m.count - 1;
    keys[k] = Vec3<float>(float(j * j), float(3 - 2 * j), float(0.5 * j + 1));
    exact[k] = Vec3<double>(keys[k].x, keys[k].y, keys[k].z);
  }
  for (int n = -5; n <= 105; ++n) {
    const float t = float(n) / 100.0f;
    int seg;
    float w;
    motion_segment(m, t, seg, w);
    const Vec3<float> p = interpolate_keys<K>(keys, seg, w);
    const Vec3<double> e = polyline(m, exact, t);
    EXPECT_NEAR(p.x, e.x, 1e-5) << "K " << K << " count " << m.count << " t " << t;
    EXPECT_NEAR(p.y, e.y, 1e-5) << "K " << K << " count " << m.count << " t " << t;
    EXPECT_NEAR(p.z, e.z, 1e-5) << "K " << K << " count " << m.count << " t " << t;
  }
}

TEST(CornerSelection, InterpolatedKeysFollowThePolylineThroughTheKeys) {
  MotionKeys two;
  two.count = 2;
  two.time[0] = 0.0f, two.time[1] = 1.0f;
  check_path<2>(two);
  MotionKeys three;
  three.count = 3;
  three.time[0] = 0.0f, three.time[1] = 0.3f, three.time[2] = 1.0f, three.time[3] = 1.0f;
  check_path<4>(three);
  MotionKeys four;
  four.count = 4;
  four.time[0] = 0.0f, four.time[1] = 0.2f, four.time[2] = 0.5f, four.time[3] = 1.0f;
  check_path<4>(four);
}

}  // namespace
}  // namespace reyes
