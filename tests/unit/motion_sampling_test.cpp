// Motion blur and depth of field in the shared math: the sampler's time and lens strata and its
// three strategies, the thin lens against a ray traced by hand, the bound over keys and lens,
// and the 3D rasterizer's faster sample loops against testing every sample of the region.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "reyes/core/rasterize_moving.h"
#include "reyes/core/split_decision.h"
#include "reyes/scene/scene.h"

namespace reyes {
namespace {

CameraT<double> perspective_camera(int w, int h, double fov, double radius, double focus) {
  RenderOptions o;
  o.xres = w;
  o.yres = h;
  o.projection = Projection::kPerspective;
  o.fov = float(fov);
  update_camera(o);
  Camera c = o.camera;
  c.lens_radius = radius;
  c.focal_distance = focus;
  return c;
}

TEST(MotionSampling, PermuteIndexIsABijection) {
  for (uint32_t n = 1; n <= 300; ++n)
    for (uint32_t seed : {0u, 7u, 0xdeadbeefu}) {
      std::set<uint32_t> seen;
      for (uint32_t i = 0; i < n; ++i) {
        const uint32_t p = permute_index(i, n, seed);
        ASSERT_LT(p, n);
        seen.insert(p);
      }
      ASSERT_EQ(seen.size(), n) << "n " << n << " seed " << seed;
    }
}

// Every pixel's samples fall in distinct time strata and distinct lens strata (one sample each).
TEST(MotionSampling, EachPixelCoversTheShutterAndTheLensEvenly) {
  for (auto [sx, sy] : {std::pair{4, 4}, {2, 8}, {3, 5}, {1, 16}}) {
    for (TimeLensStrategy st :
         {TimeLensStrategy::kRandom, TimeLensStrategy::kCoherent, TimeLensStrategy::kRepetitive}) {
      SamplerParams p;
      p.strata_x = sx;
      p.strata_y = sy;
      p.time_lens = st;
      p.seed = 3;
      const int n = p.spp();
      for (int py = 0; py < 9; ++py)
        for (int px = 0; px < 9; ++px) {
          std::set<int> times;
          std::set<std::pair<int, int>> lens;
          for (int s = 0; s < n; ++s) {
            const SampleRecord r = make_sample(p, px, py, s);
            ASSERT_GE(r.time, 0.0f);
            ASSERT_LT(r.time, 1.0f);
            const int ts = int(r.time * float(n));
            times.insert(ts);
            EXPECT_EQ(uint32_t(ts), time_stratum(p, px, py, s));
            lens.insert({int(r.lens_u * float(sx)), int(r.lens_v * float(sy))});
          }
          EXPECT_EQ(int(times.size()), n);
          EXPECT_EQ(int(lens.size()), n);
        }
    }
  }
}

TEST(MotionSampling, StrategiesShareThePatternAsDocumented) {
  SamplerParams p;
  p.repeat_tile = 3;
  auto same = [&](int ax, int ay, int bx, int by, int s) {
    const SampleRecord a = make_sample(p, ax, ay, s), b = make_sample(p, bx, by, s);
    return a.time == b.time && a.lens_u == b.lens_u && a.lens_v == b.lens_v;
  };
  p.time_lens = TimeLensStrategy::kCoherent;
  EXPECT_TRUE(same(0, 0, 17, 5, 3));
  p.time_lens = TimeLensStrategy::kRepetitive;
  EXPECT_TRUE(same(1, 2, 4, 8, 3));
  EXPECT_FALSE(same(1, 2, 2, 2, 3));
  p.time_lens = TimeLensStrategy::kRandom;
  EXPECT_FALSE(same(1, 2, 4, 8, 3));
  // The tabulated entries are the samples' own.
  for (TimeLensStrategy st :
       {TimeLensStrategy::kRandom, TimeLensStrategy::kCoherent, TimeLensStrategy::kRepetitive}) {
    p.time_lens = st;
    const int W = 7;
    for (int py = 0; py < 5; ++py)
      for (int px = 0; px < W; ++px)
        for (int s = 0; s < p.spp(); ++s) {
          const SampleTimeLens e = time_lens_entry(p, W, time_lens_index(p, W, px, py, s));
          const SampleRecord r = make_sample(p, px, py, s);
          float lx, ly;
          concentric_disk(r.lens_u, r.lens_v, lx, ly);
          EXPECT_EQ(e.time, r.time);
          EXPECT_EQ(e.lens_x, lx);
          EXPECT_EQ(e.lens_y, ly);
        }
  }
}

TEST(MotionSampling, ConcentricDiskStaysOnTheDisk) {
  for (int i = 0; i <= 64; ++i)
    for (int j = 0; j <= 64; ++j) {
      float x, y;
      concentric_disk(float(i) / 64.0f, float(j) / 64.0f, x, y);
      EXPECT_LE(x * x + y * y, 1.0f + 1e-5f);
    }
}

// The shared quarter-turn sine and cosine against libm in double: within two float ulps of
// the true values over the whole range the disk map uses.
TEST(MotionSampling, QuarterTurnSineAndCosineAreWithinTwoUlps) {
  const double kQuarterPi = 0.78539816339744830962;
  double worst = 0;
  for (int i = -4096; i <= 4096; ++i) {
    const float x = float(kQuarterPi * i / 4096.0);
    float s, c;
    sin_cos_quarter_turn(x, s, c);
    const double ts = std::sin(double(x)), tc = std::cos(double(x));
    const double ulp_s = std::max(std::fabs(std::nextafter(float(ts), 2.0f) - float(ts)), 1e-45f);
    const double ulp_c = std::fabs(std::nextafter(float(tc), 2.0f) - float(tc));
    worst = std::max({worst, std::fabs(s - ts) / ulp_s, std::fabs(c - tc) / ulp_c});
  }
  EXPECT_LE(worst, 2.0);
}

// Shirley and Chiu's map written out in double with libm: the shared one (polynomial, rounded
// alike on host and device) lands within 1e-6 of it everywhere on a 129 x 129 grid.
TEST(MotionSampling, ConcentricDiskMatchesTheClosedForm) {
  const double kQuarterPi = 0.78539816339744830962;
  double worst = 0;
  for (int i = 0; i <= 128; ++i)
    for (int j = 0; j <= 128; ++j) {
      const float u = float(i) / 128.0f, v = float(j) / 128.0f;
      float x, y;
      concentric_disk(u, v, x, y);
      const double a = 2.0 * u - 1.0, b = 2.0 * v - 1.0;
      double r = 0, phi = 0;
      if (a == 0 && b == 0) {
      } else if (std::fabs(a) > std::fabs(b)) {
        r = a, phi = kQuarterPi * (b / a);
      } else {
        r = b, phi = 2 * kQuarterPi - kQuarterPi * (a / b);
      }
      worst = std::max({worst, std::fabs(x - r * std::cos(phi)), std::fabs(y - r * std::sin(phi))});
    }
  EXPECT_LT(worst, 1e-6);
}

// The thin lens against a ray traced by hand: the ray from lens point L through P meets the
// plane of focus at Q; the sample the point lands on is Q's pinhole image.
TEST(MotionSampling, LensShiftIsTheThinLensImage) {
  const CameraT<double> cam = perspective_camera(320, 240, 45, 0.3, 7.0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1), zd(1.5, 40);
  for (int i = 0; i < 200; ++i) {
    const Vec3<double> P(u(rng) * 3, u(rng) * 2, zd(rng));
    double lx = u(rng), ly = u(rng);
    if (lx * lx + ly * ly > 1) continue;
    const Vec3<double> L(cam.lens_radius * lx, cam.lens_radius * ly, 0);
    const double t = cam.focal_distance / P.z;
    const Vec3<double> Q(L.x + (P.x - L.x) * t, L.y + (P.y - L.y) * t, cam.focal_distance);
    const Vec3<double> expected = project_to_raster(cam, Q);
    Vec3<double> got = project_to_raster(cam, P);
    double dx, dy;
    lens_shift_raster(cam, P.z, lx, ly, dx, dy);
    EXPECT_NEAR(got.x + dx, expected.x, 1e-9);
    EXPECT_NEAR(got.y + dy, expected.y, 1e-9);
    // Within the circle of confusion of any depth range that holds P.
    double cx, cy;
    circle_of_confusion_raster(cam, P.z * 0.9, P.z * 1.1, cx, cy);
    EXPECT_LE(std::fabs(dx), cx + 1e-12);
    EXPECT_LE(std::fabs(dy), cy + 1e-12);
  }
  double dx, dy;
  lens_shift_raster(cam, cam.focal_distance, 1.0, 0.0, dx, dy);  // in focus: no shift
  EXPECT_NEAR(dx, 0, 1e-12);
}

// A micropolygon with random corners at K keys: every sample's corners lie in moving_region.
template <int K>
void random_micropolygon(std::mt19937& rng, Vec3<float> (&P)[4][K], double motion_px) {
  std::uniform_real_distribution<float> u(-1, 1);
  const Vec3<float> c(u(rng) * 2, u(rng) * 1.5f, 10 + u(rng) * 4);
  const float m = float(motion_px) / 30.0f;
  const Vec3<float> drift(u(rng) * m, u(rng) * m, u(rng) * m);
  for (int q = 0; q < 4; ++q) {
    const Vec3<float> off(u(rng) * 0.08f, u(rng) * 0.08f, u(rng) * 0.05f);
    for (int k = 0; k < K; ++k) {
      const float f = K > 1 ? float(k) / float(K - 1) : 0.0f;
      P[q][k] = Vec3<float>(c.x + off.x + drift.x * f, c.y + off.y + drift.y * f * f,
                            c.z + off.z + drift.z * f);
    }
  }
}

// Four motion keys at uneven times: piecewise-linear motion.
MotionKeys uneven_four_keys() {
  MotionKeys motion;
  motion.count = 4;
  const float times[4] = {0, 0.2f, 0.7f, 1};
  for (int k = 0; k < 4; ++k) motion.time[k] = times[k];
  return motion;
}

TEST(MotionSampling, EverySampleSeesTheMicropolygonInsideItsRegion) {
  const CameraT<float> cam = perspective_camera(160, 120, 40, 0.4, 9.0).as<float>();
  const MotionKeys motion = uneven_four_keys();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 1);
  for (int i = 0; i < 300; ++i) {
    Vec3<float> P[4][4];
    random_micropolygon<4>(rng, P, 20);
    float x0, y0, x1, y1;
    ASSERT_TRUE(moving_region<4>(cam, P, x0, y0, x1, y1));
    for (int j = 0; j < 50; ++j) {
      SampleTimeLens tl{u(rng), 0, 0};
      concentric_disk(u(rng), u(rng), tl.lens_x, tl.lens_y);
      RasterVertex<float> c[4];
      moving_corners<4>(cam, motion, P, tl, c);
      for (const RasterVertex<float>& v : c) {
        ASSERT_TRUE(v.valid);
        EXPECT_GE(double(v.p.x) / kSubpixel, x0);
        EXPECT_LE(double(v.p.x) / kSubpixel, x1);
        EXPECT_GE(double(v.p.y) / kSubpixel, y0);
        EXPECT_LE(double(v.p.y) / kSubpixel, y1);
      }
    }
  }
}

// The random strategy's per-sample lens pre-reject is sound: every corner a sample places (at
// its time in the slice, through its lens position) lies inside the reach it is tested against,
// so no corner bound, and no triangle, can hold a sample the reach rejects. And it is worth its
// test: with a circle of confusion much larger than the micropolygon, it rejects most of the
// samples of the slice's region.
TEST(MotionSampling, LensReachHoldsEveryCornerASamplePlaces) {
  for (double lens_radius : {0.6, 6.0}) {  // a lens, and one with ten times its blur
    SCOPED_TRACE(lens_radius);
    const CameraT<float> cam = perspective_camera(160, 120, 40, lens_radius, 9.0).as<float>();
    const MotionKeys motion = uneven_four_keys();
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> u(0, 1);
    const int slices = 8;
    size_t in_region = 0, rejected = 0;
    for (int i = 0; i < 300; ++i) {
      Vec3<float> P[4][4];
      random_micropolygon<4>(rng, P, 20);
      for (int j = 0; j < slices; ++j) {
        const float t0 = float(j) / slices, t1 = float(j + 1) / slices;
        const SliceBound<float> b = moving_slice_bound<4>(cam, motion, P, t0, t1);
        const LensReach<float> reach = lens_reach(cam, b);
        float x0, y0, x1, y1;
        slice_region(cam, b, x0, y0, x1, y1);
        for (int n = 0; n < 40; ++n) {
          SampleTimeLens tl{std::min(t0 + u(rng) * (t1 - t0), std::nextafter(t1, 0.0f)), 0, 0};
          concentric_disk(u(rng), u(rng), tl.lens_x, tl.lens_y);
          RasterVertex<float> c[4];
          moving_corners<4>(cam, motion, P, tl, c);
          for (const RasterVertex<float>& v : c) {
            ASSERT_TRUE(v.valid);
            ASSERT_FALSE(outside_lens_reach(reach, tl, int32_t(v.p.x), int32_t(v.p.y)))
                << "micropolygon " << i << " slice " << j << ": corner (" << v.p.x << ", " << v.p.y
                << ") outside its lens reach";
          }
          // A sample anywhere in the slice's region, seen through this lens position.
          const int32_t sx = int32_t(std::floor((x0 + u(rng) * (x1 - x0)) * kSubpixel));
          const int32_t sy = int32_t(std::floor((y0 + u(rng) * (y1 - y0)) * kSubpixel));
          ++in_region;
          rejected += outside_lens_reach(reach, tl, sx, sy);
        }
      }
    }
    EXPECT_GT(double(rejected) / double(in_region), lens_radius > 1 ? 0.9 : 0.6)
        << rejected << " of " << in_region << " region samples rejected";
  }
}

// The strategy-specific sample loops (per pattern cell, per time slice) cover exactly the
// samples that testing every sample of the whole region covers, with the same depths.
template <int K>
void expect_same_coverage(TimeLensStrategy strategy, double motion_px, double lens_radius) {
  const int W = 48, H = 40;
  const CameraT<float> cam = perspective_camera(W, H, 30, lens_radius, 9.0).as<float>();
  MotionKeys motion;
  motion.count = K;
  for (int k = 0; k < K; ++k) motion.time[k] = K > 1 ? float(k) / float(K - 1) : 0.0f;
  RasterTarget target;
  target.width = W;
  target.height = H;
  target.sampler.strata_x = 3;
  target.sampler.strata_y = 4;
  target.sampler.time_lens = strategy;
  target.sampler.repeat_tile = 3;
  target.near_clip = 1e-3f;
  target.far_clip = 1e30f;
  target.rasterizer = Rasterizer::kBoundingBox;
  const int spp = target.sampler.spp();
  const uint64_t n = time_lens_count(target.sampler, W, H);
  std::vector<float> tl(static_cast<size_t>(n) * 3);
  std::vector<uint16_t> strata(static_cast<size_t>(n));
  for (uint64_t i = 0; i < n; ++i) {
    const SampleTimeLens e = time_lens_entry(target.sampler, W, i);
    tl[i * 3] = e.time, tl[i * 3 + 1] = e.lens_x, tl[i * 3 + 2] = e.lens_y;
    int px, py, s;
    time_lens_pixel(target.sampler, W, i, px, py, s);
    strata[(i / uint64_t(spp)) * uint64_t(spp) + time_stratum(target.sampler, px, py, s)] =
        uint16_t(s);
  }
  target.time_lens = tl.data();
  target.time_stratum_sample = strata.data();
  std::mt19937 rng(23);
  size_t covered = 0;
  for (int i = 0; i < 120; ++i) {
    Vec3<float> P[4][K];
    random_micropolygon<K>(rng, P, motion_px);
    std::set<std::tuple<uint32_t, float>> fast, all;
    auto visit_fast = [&](uint32_t s, float z, const float*) { fast.insert({s, z}); };
    rasterize_moving_micropolygon<K>(target, cam, motion, P, false, false, visit_fast);
    float x0, y0, x1, y1;
    ASSERT_TRUE(moving_region<K>(cam, P, x0, y0, x1, y1));
    for (int py = std::max(0, int(std::floor(y0))); py <= std::min(H - 1, int(std::floor(y1)));
         ++py)
      for (int px = std::max(0, int(std::floor(x0))); px <= std::min(W - 1, int(std::floor(x1)));
           ++px)
        for (int s = 0; s < spp; ++s) {
          int32_t sx, sy;
          sample_position(target.sampler, px, py, s, sx, sy);
          const uint32_t index = uint32_t((py * W + px) * spp + s);
          auto visit_all = [&](float z, const float*) { all.insert({index, z}); };
          rasterize_moving_sample<K>(target, cam, motion, P, false, false, px, py, s, sx, sy,
                                     visit_all);
        }
    EXPECT_EQ(fast, all) << "micropolygon " << i;
    covered += all.size();
  }
  EXPECT_GT(covered, 100u);  // the micropolygons are on screen and cover samples
}

TEST(MotionSampling, FastLoopsCoverWhatTheWholeRegionCovers) {
  for (TimeLensStrategy st :
       {TimeLensStrategy::kRandom, TimeLensStrategy::kCoherent, TimeLensStrategy::kRepetitive}) {
    SCOPED_TRACE(int(st));
    expect_same_coverage<2>(st, 25, 0);    // motion blur
    expect_same_coverage<4>(st, 25, 0.3);  // both, piecewise-linear motion
    expect_same_coverage<1>(st, 0, 0.5);   // depth of field only
  }
}

// Bound: a patch off screen at the first key and on screen at the second must not be culled;
// behind a lens, one just outside the screen by less than its circle of confusion neither.
TEST(MotionSampling, BoundCoversEveryKeyAndTheCircleOfConfusion) {
  SplitParams<float> params;
  params.camera = perspective_camera(64, 64, 40, 0, 10).as<float>();
  params.cull_padding = 2;
  auto square = [](float cx, float z) {
    BezierPatch<float> p;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) p.at(r, c) = Vec3<float>(cx + c * 0.1f, r * 0.1f, z);
    return p;
  };
  // x = 20 at depth 10 is far off screen (the view spans about +-3.6); x = 0 is centred.
  const BezierPatch<float> keys[2] = {square(20, 10), square(0, 10)};
  EXPECT_EQ(decide_bound_keys<1>(keys, 0, 0, params).action, BoundAction::kCullFrustum);
  EXPECT_NE(decide_bound_keys<2>(keys, 0, 0, params).action, BoundAction::kCullFrustum);
  // Just outside the right edge at depth 30 (out of focus at 10): culled by a pinhole, not by a
  // lens whose circle of confusion there is many pixels.
  const float edge = 30 * std::tan(20 * float(M_PI) / 180) * 1.15f;
  const BezierPatch<float> out = square(edge, 30);
  EXPECT_EQ(decide_bound(out, 0, 0, params).action, BoundAction::kCullFrustum);
  params.camera.lens_radius = 1.0f;
  EXPECT_NE(decide_bound(out, 0, 0, params).action, BoundAction::kCullFrustum);
}

}  // namespace
}  // namespace reyes
