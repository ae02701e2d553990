// The forward error model (reyes/core/float_error.h, shading_error.h) against measurements it
// does not take part in: float arithmetic (plain, and fused multiply-adds written with std::fma)
// against double on random patches far from the origin; perturbations of exactly the modelled
// size against the closed form of a cross product's angle; random inputs inside a shading
// bound against shade_vertex's output.
#include "reyes/core/float_error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "reyes/core/bezier.h"
#include "reyes/core/shading.h"
#include "reyes/core/shading_error.h"

namespace reyes {
namespace {

namespace fe = float_error;

// A random bicubic patch of size `size` around `centre`.
BezierPatch<double> random_patch(std::mt19937& rng, Vec3d centre, double size) {
  std::uniform_real_distribution<double> d(-size, size);
  BezierPatch<double> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      p.at(r, c) = centre + Vec3d(size * (c / 1.5 - 1) + 0.3 * d(rng),
                                  size * (r / 1.5 - 1) + 0.3 * d(rng), 0.5 * d(rng));
  return p;
}

double max_coord(const BezierPatch<double>& p, int c) {
  double m = 0;
  for (const Vec3d& q : p.p) m = std::max(m, std::fabs(q[c]));
  return m;
}

// A leaf `depth` splits below `root` along a random path, in float and in double alike.
template <typename T>
BezierPatch<T> leaf_of(const BezierPatch<T>& root, const std::vector<int>& path) {
  BezierPatch<T> p = root;
  for (int step : path) {
    BezierPatch<T> lo, hi;
    split_patch(p, (step & 1) != 0, lo, hi);
    p = (step & 2) ? hi : lo;
  }
  return p;
}

// evaluate_patch's P written with fused multiply-adds: another float implementation.
Vec3f fma_position(const BezierPatch<float>& p, float u, float v) {
  float wu[4], wv[4];
  bernstein3(u, wu);
  bernstein3(v, wv);
  Vec3f row[4];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 3; ++c) {
      float s = p.at(r, 0)[c] * wu[0];
      for (int k = 1; k < 4; ++k) s = std::fma(p.at(r, k)[c], wu[k], s);
      row[r][c] = s;
    }
  Vec3f out;
  for (int c = 0; c < 3; ++c) {
    float s = row[0][c] * wv[0];
    for (int k = 1; k < 4; ++k) s = std::fma(row[k][c], wv[k], s);
    out[c] = s;
  }
  return out;
}

TEST(FloatError, GammaIsTheRelativeErrorOfNRoundings) {
  EXPECT_DOUBLE_EQ(fe::gamma(1, fe::kFloatU), fe::kFloatU / (1 - fe::kFloatU));
  EXPECT_GT(fe::gamma(10, fe::kFloatU), 10 * fe::kFloatU);
  EXPECT_LT(fe::gamma(10, fe::kFloatU), 10.001 * fe::kFloatU);
  EXPECT_EQ(fe::unit_roundoff<float>(), std::ldexp(1.0, -24));
  EXPECT_EQ(fe::unit_roundoff<double>(), std::ldexp(1.0, -53));
}

// Leaf control points and grid positions, float (two ways) against double, far from the origin
// and near it: within the bound everywhere, and the bound not absurdly loose.
TEST(FloatError, PositionBoundContainsFloatErrorAtEveryMagnitude) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> step(0, 3);
  double worst_ratio = 0;
  for (double offset : {0.0, 10.0, 1e3, 1e5}) {
    for (int trial = 0; trial < 40; ++trial) {
      const BezierPatch<double> root =
          random_patch(rng, Vec3d(offset, -0.7 * offset, offset + 5), 1.0);
      const BezierPatch<float> rootf = convert_patch<float>(root);
      const int depth = trial % 9;
      std::vector<int> path(static_cast<size_t>(depth));
      for (int& s : path) s = step(rng);
      const BezierPatch<double> leafd = leaf_of(root, path);
      const BezierPatch<float> leaff = leaf_of(rootf, path);
      for (int c = 0; c < 3; ++c) {
        const double bound = fe::leaf_control_error(max_coord(root, c), depth, fe::kFloatU);
        for (int i = 0; i < 16; ++i) {
          const double err = std::fabs(double(leaff.p[i][c]) - leafd.p[i][c]);
          ASSERT_LE(err, bound) << "offset " << offset << " depth " << depth;
        }
      }
      for (int i = 0; i <= 8; ++i)
        for (int j = 0; j <= 8; ++j) {
          const float s = float(i) / 8, t = float(j) / 8;
          const PatchSample<double> exact = evaluate_patch(leafd, double(s), double(t));
          const Vec3f plain = evaluate_patch(leaff, s, t).P, fused = fma_position(leaff, s, t);
          for (int c = 0; c < 3; ++c) {
            const double bound =
                fe::position_error(max_coord(root, c), depth, std::fabs(exact.dPdu[c]),
                                   std::fabs(exact.dPdv[c]), fe::kFloatU);
            for (const float got : {plain[c], fused[c]}) {
              const double err = std::fabs(double(got) - exact.P[c]);
              ASSERT_LE(err, bound) << "offset " << offset << " depth " << depth;
              worst_ratio = std::max(worst_ratio, err / bound);
            }
          }
        }
    }
  }
  // A bound that never comes within a factor 100 of the error it bounds checks little.
  EXPECT_GT(worst_ratio, 0.01);
}

// The cross product's angle under perturbations of the modelled size: the bound against the
// angle computed in double.
TEST(FloatError, CrossAngleBoundContainsPerturbationsOfItsSize) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  auto random_vec = [&] { return Vec3d(n(rng), n(rng), n(rng)); };
  double worst = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vec3d a = random_vec(), b = random_vec() * std::exp(n(rng));
    const Vec3d x = cross(a, b);
    const double len = length(x);
    const Vec3d unit = x * (1 / len);
    const double scale = 1e-4 * std::exp(2 * n(rng));
    const Vec3d da = random_vec() * (scale * length(a)), db = random_vec() * (scale * length(b));
    const Vec3d y = cross(a + da, b + db);
    const double angle = std::atan2(length(cross(x, y)), dot(x, y));
    const double bound = fe::cross_angle_error(length(a), length(b), length(da), length(db),
                                               std::fabs(dot(da, unit)), std::fabs(dot(db, unit)),
                                               len, fe::kDoubleU);
    ASSERT_LE(angle, bound) << "trial " << trial;
    if (bound < 1) worst = std::max(worst, angle / bound);
  }
  EXPECT_GT(worst, 0.3);  // the first-order terms are the whole story for small perturbations
}

TEST(FloatError, SnapMarginSaysWhenARoundingCanChange) {
  // 10.5 / 256 px lies on a rounding boundary: any error may move it.
  EXPECT_LE(fe::snap_margin(10.5 / 256, 1e-9, fe::kFloatU), 0.0);
  // A quarter unit from the boundary: an error of 1/1024 px cannot.
  const double x = 10.25 / 256;
  EXPECT_GT(fe::snap_margin(x, 0.2 / 1024, fe::kFloatU), 0.0);
  EXPECT_LE(fe::snap_margin(x, 0.3 / 256, fe::kFloatU), 0.0);
}

// shade_vertex moved by inputs anywhere inside the bound's P and N: within the bound, for every
// surface and light kind, away from grazing.
TEST(FloatError, ShadingBoundContainsShadingOfPerturbedInputs) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> uni(0, 1);
  Light lights[3];
  lights[0].type = LightType::kAmbient;
  lights[0].color[0] = lights[0].color[1] = lights[0].color[2] = 0.1f;
  lights[1].type = LightType::kDistant;
  lights[1].direction[0] = 0.3f, lights[1].direction[1] = -1, lights[1].direction[2] = 0.6f;
  lights[2].type = LightType::kPoint;
  lights[2].position[0] = 2, lights[2].position[1] = 3, lights[2].position[2] = 1;
  lights[2].color[0] = lights[2].color[1] = lights[2].color[2] = 9;
  int checked = 0;
  for (SurfaceType surface : {SurfaceType::kMatte, SurfaceType::kPlastic, SurfaceType::kMetal,
                              SurfaceType::kDefault, SurfaceType::kShowNormal}) {
    Material m;
    m.surface = surface;
    m.roughness = 0.08f;
    for (int trial = 0; trial < 3000; ++trial) {
      const Vec3d P(n(rng), n(rng), 4 + n(rng));
      const Vec3d N = Vec3d(n(rng), n(rng), n(rng)) * 2.0;
      const double position = 1e-4 * uni(rng), normal = 3e-3 * uni(rng);
      fe::ShadingErrorInput in;
      in.material = &m;
      in.lights = lights;
      in.light_count = 3;
      in.P = P, in.N = N, in.position = position, in.normal = normal;
      in.u = fe::kDoubleU;
      const fe::ShadingError e = fe::shading_error(in);
      if (e.grazing) continue;
      const ShadingPoint sp{0, 0, 0, 0, 0, 0};
      const Vec3d c0 = shade_vertex<double>(m, lights, 3, P, N, sp);
      for (int k = 0; k < 8; ++k) {
        // Another P within `position`, another N within `normal` of N's direction.
        Vec3d dp(n(rng), n(rng), n(rng));
        dp = dp * (position * uni(rng) / length(dp));
        Vec3d axis = cross(N, Vec3d(n(rng), n(rng), n(rng)));
        axis = axis * (1 / length(axis));
        const double a = normal * uni(rng);
        const Vec3d Nu = N * (1 / length(N));
        const Vec3d N2 = Nu * std::cos(a) + cross(axis, Nu) * std::sin(a);
        const Vec3d c1 = shade_vertex<double>(m, lights, 3, P + dp, N2, sp);
        for (int c = 0; c < 3; ++c)
          ASSERT_LE(std::fabs(c1[c] - c0[c]), e.bound[c] + 1e-15)
              << "surface " << int(surface) << " trial " << trial;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 50000);
}

// On the specular terminator (N.L within its bound of 0) a light's whole specular term may be
// skipped on one side and not on the other: a wide lobe (roughness 0.5) seen from the front,
// normals turned across N.L = 0 within their bound.
TEST(FloatError, ShadingBoundHoldsAcrossTheSpecularTerminator) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1, 1);
  Light light;
  light.type = LightType::kDistant;
  light.direction[0] = -1, light.direction[1] = 0, light.direction[2] = 0;  // L = +x
  Material m;
  m.surface = SurfaceType::kPlastic;
  m.roughness = 0.5f;
  const Vec3d P(0, 0, 4);  // V = -z
  const double normal = 3e-3;
  double largest_jump = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double a = 0.8 * uni(rng), eps = 1e-3 * uni(rng);
    const Vec3d N = Vec3d(eps, std::sin(a), -std::cos(a));
    fe::ShadingErrorInput in;
    in.material = &m;
    in.lights = &light;
    in.light_count = 1;
    in.P = P, in.N = N, in.position = 0, in.normal = normal;
    in.u = fe::kDoubleU;
    const fe::ShadingError e = fe::shading_error(in);
    ASSERT_FALSE(e.grazing);
    const ShadingPoint sp{0, 0, 0, 0, 0, 0};
    const Vec3d c0 = shade_vertex<double>(m, &light, 1, P, N, sp);
    for (const double turn : {-normal, normal}) {  // about y: moves N.L across 0
      const Vec3d N2(N.x * std::cos(turn) + N.z * std::sin(turn), N.y,
                     -N.x * std::sin(turn) + N.z * std::cos(turn));
      const Vec3d c1 = shade_vertex<double>(m, &light, 1, P, N2, sp);
      for (int c = 0; c < 3; ++c) {
        ASSERT_LE(std::fabs(c1[c] - c0[c]), e.bound[c]) << "trial " << trial;
        largest_jump = std::max(largest_jump, std::fabs(c1[c] - c0[c]));
      }
    }
  }
  EXPECT_GT(largest_jump, 0.05);  // the terminator was crossed with a lobe worth the name
}

}  // namespace
}  // namespace reyes
