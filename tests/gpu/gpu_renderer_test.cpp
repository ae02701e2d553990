// The CUDA renderer against the CPU reference, fixture by fixture: leaf sets, grids, coverage,
// winners and images (every channel); determinism; megakernel vs multipass; every kernel
// variant against the default; the overflow rerun. Through the one render entry point
// (reyes/backend/render.h). Each test skips (with the reason) where no CUDA device is present,
// as on CI.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "gpu/gpu_test_support.h"
#include "render_cli.h"
#include "reyes/backend/render.h"
#include "reyes/compare/oracle.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {
namespace {

using namespace gpu_test;

struct Case {
  const char* fixture;
  const char* resolution;
  Rasterizer rasterizer;
};

// Prints the case by name: the default prints its bytes (pointers), which would make CTest's
// test names change from run to run.
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.fixture << (c.resolution[0] ? " " : "") << c.resolution
      << (c.rasterizer == Rasterizer::kNearest ? " nearest" : " bbox");
}

class GpuVsReference : public ::testing::TestWithParam<Case> {};

TEST_P(GpuVsReference, StagesAndImageMatch) {
  REYES_REQUIRE_GPU();
  const Case& c = GetParam();
  Scene scene = fixture(c.fixture, c.resolution);
  RenderSettings s = settings_with(c.rasterizer, true);
  FrameOutput ref = cpu_render(scene, s);
  for (GpuSchedule schedule : {GpuSchedule::kMegakernel, GpuSchedule::kMultipass}) {
    SCOPED_TRACE(schedule_label(schedule));
    FrameOutput g = gpu_render(scene, s, schedule);
    EXPECT_EQ(g.stages.info.backend, "gpu");
    EXPECT_EQ(g.stats.patches_in, ref.stats.patches_in);
    EXPECT_EQ(g.stats.samples_total, ref.stats.samples_total);
    ASSERT_EQ(g.stages.samples.size(), ref.stages.samples.size());
    // Canonical order holds.
    for (size_t i = 1; i < g.stages.leaves.size(); ++i)
      ASSERT_TRUE(leaf_less(g.stages.leaves[i - 1], g.stages.leaves[i]));
    if (gpu_verification_build()) {
      // Strict IEEE on both sides: every stage equals the reference's bit for bit (colours
      // within float rounding: pow/exp differ between the host's libm and CUDA's).
      ASSERT_EQ(g.stages.leaves.size(), ref.stages.leaves.size());
      size_t leaf_mismatch = 0;
      for (size_t i = 0; i < ref.stages.leaves.size(); ++i)
        leaf_mismatch += !same_leaf(g.stages.leaves[i], ref.stages.leaves[i]);
      EXPECT_EQ(leaf_mismatch, 0u);
      EXPECT_EQ(g.stats.bound_tests, ref.stats.bound_tests);
      EXPECT_EQ(g.stats.splits, ref.stats.splits);
      EXPECT_EQ(g.stats.eye_splits, ref.stats.eye_splits);
      EXPECT_EQ(g.stats.culled_frustum, ref.stats.culled_frustum);
      EXPECT_EQ(g.stats.culled_backface, ref.stats.culled_backface);
      EXPECT_EQ(g.stats.eye_split_dropped, ref.stats.eye_split_dropped);
      EXPECT_EQ(g.stats.max_split_depth, ref.stats.max_split_depth);
      EXPECT_EQ(g.stats.grids, ref.stats.grids);
      EXPECT_EQ(g.stats.micropolygons, ref.stats.micropolygons);
      EXPECT_EQ(g.stats.displaced_outside_bound, ref.stats.displaced_outside_bound);
      EXPECT_EQ(g.stats.samples_tested, ref.stats.samples_tested);
      EXPECT_EQ(g.stats.samples_covered, ref.stats.samples_covered);
      ASSERT_EQ(g.stages.grids.size(), ref.stages.grids.size());
      ASSERT_EQ(g.stages.P.size(), ref.stages.P.size());
      size_t p_mismatch = 0, ci_far = 0;
      for (size_t i = 0; i < ref.stages.P.size(); ++i) {
        p_mismatch += g.stages.P[i] != ref.stages.P[i] || g.stages.N[i] != ref.stages.N[i];
        ci_far += std::fabs(g.stages.Ci[i] - ref.stages.Ci[i]) >
                  1e-5f * std::max(1.0f, std::fabs(ref.stages.Ci[i]));
      }
      EXPECT_EQ(p_mismatch, 0u);
      EXPECT_EQ(ci_far, 0u);
      size_t key_mismatch = 0, winner_mismatch = 0;
      for (size_t i = 0; i < ref.stages.samples.size(); ++i) {
        key_mismatch += g.stages.samples[i].key != ref.stages.samples[i].key;
        winner_mismatch += g.stages.samples[i].grid != ref.stages.samples[i].grid ||
                           g.stages.samples[i].mp != ref.stages.samples[i].mp;
      }
      EXPECT_EQ(key_mismatch, 0u);
      EXPECT_EQ(winner_mismatch, 0u);
      ImageDiff d = image_diff(g.image, ref.image);
      EXPECT_LT(d.max_abs, 1e-4) << "mean " << d.mean_abs;
    } else {
      // Production build (FMA contraction on the device): leaf sets may differ where a split
      // metric sits within float rounding of its threshold; coverage differs at edges only.
      const size_t ld = leaf_key_differences(g.stages.leaves, ref.stages.leaves);
      EXPECT_LE(double(ld), 0.01 * double(ref.stages.leaves.size()) + 4) << ld << " leaves differ";
      const double cov_g = double(g.stats.samples_covered),
                   cov_r = double(ref.stats.samples_covered);
      EXPECT_LE(std::fabs(cov_g - cov_r), 0.002 * cov_r + 16);
      ImageDiff d = image_diff(g.image, ref.image);
      EXPECT_LT(d.mean_abs, 2e-3) << "max " << d.max_abs;
      EXPECT_LT(d.frac_over, 0.005) << "max " << d.max_abs;
    }
    // In both builds: the oracle on the GPU's own dumps. Projection and depth interpolation are
    // unfused on the device (reyes/core/rounded.h), so the exact fill-rule and key rule holds
    // whatever the compiler contracted elsewhere.
    if (c.rasterizer == Rasterizer::kBoundingBox) {
      const OracleResult r = run_oracle(g.stages);
      SCOPED_TRACE(oracle_summary(r));
      ASSERT_TRUE(r.applicable);
      EXPECT_EQ(r.gated_mismatches(), 0u);
      EXPECT_EQ(r.illegal_winners, 0u);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, GpuVsReference,
    ::testing::Values(Case{"flat_patch.rib", "", Rasterizer::kBoundingBox},
                      Case{"shared_edge.rib", "", Rasterizer::kBoundingBox},
                      Case{"sphere.rib", "", Rasterizer::kBoundingBox},
                      Case{"eye_split.rib", "", Rasterizer::kBoundingBox},
                      Case{"bspline_mesh.rib", "", Rasterizer::kBoundingBox},
                      Case{"teapot.rib", "", Rasterizer::kBoundingBox},
                      Case{"teapot.rib", "320x240", Rasterizer::kNearest},
                      Case{"sphere.rib", "", Rasterizer::kNearest},
                      // Displacement in Dice (docs/displacement.md).
                      Case{"displaced_sphere.rib", "", Rasterizer::kBoundingBox},
                      Case{"heightmap_plane.rib", "", Rasterizer::kBoundingBox},
                      Case{"displaced_teapot.rib", "", Rasterizer::kBoundingBox},
                      Case{"torus.rib", "", Rasterizer::kBoundingBox},
                      // RenderMan geometry beyond patches (docs/rib-subset.md).
                      Case{"quadric_sphere.rib", "", Rasterizer::kBoundingBox},
                      Case{"quadrics.rib", "", Rasterizer::kBoundingBox},
                      Case{"nurbs_torus.rib", "", Rasterizer::kBoundingBox},
                      Case{"polygon_mesh.rib", "", Rasterizer::kBoundingBox},
                      Case{"primitives.rib", "", Rasterizer::kBoundingBox},
                      // SubdivisionMesh (docs/subdivision.md).
                      Case{"subdiv_cube.rib", "", Rasterizer::kBoundingBox},
                      Case{"subdiv_shapes.rib", "", Rasterizer::kBoundingBox},
                      Case{"primitive_variables.rib", "", Rasterizer::kBoundingBox}),
    [](const ::testing::TestParamInfo<Case>& info) {
      std::string n = info.param.fixture;
      n = n.substr(0, n.find('.'));
      if (info.param.resolution[0]) n += std::string("_") + info.param.resolution;
      n += info.param.rasterizer == Rasterizer::kNearest ? "_nearest" : "_bbox";
      for (char& ch : n)
        if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

TEST(GpuRenderer, CountsPointsDisplacedPastTheirBoundAsTheReference) {
  REYES_REQUIRE_GPU();
  // Bumps of 0.5 with a bound of 0.05: most vertices move past it.
  const Scene scene = parse_rib_string(
      "Format 64 64 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" [90]\n"
      "WorldBegin\nSurface \"constant\"\n"
      "Displacement \"bumps\" \"amplitude\" [0.5] \"frequency\" [1]\n"
      "Attribute \"displacementbound\" \"sphere\" [0.05]\n"
      "Patch \"bilinear\" \"P\" [-0.5 -0.5 2  0.5 -0.5 2  -0.5 0.5 2  0.5 0.5 2]\nWorldEnd\n",
      "past_bound.rib");
  const RenderSettings s = settings_with(Rasterizer::kBoundingBox, false);
  const FrameOutput ref = cpu_render(scene, s);
  ASSERT_GT(ref.stats.displaced_outside_bound, 0u);
  for (GpuSchedule schedule : {GpuSchedule::kMegakernel, GpuSchedule::kMultipass}) {
    const FrameOutput g = gpu_render(scene, s, schedule);
    if (gpu_verification_build())
      EXPECT_EQ(g.stats.displaced_outside_bound, ref.stats.displaced_outside_bound);
    else
      EXPECT_NEAR(double(g.stats.displaced_outside_bound),
                  double(ref.stats.displaced_outside_bound),
                  0.01 * double(ref.stats.displaced_outside_bound) + 4);
  }
}

TEST(GpuRenderer, TwoRunsAreIdentical) {
  REYES_REQUIRE_GPU();
  Scene scene = fixture("teapot.rib", "");
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, true);
  FrameOutput a = gpu_render(scene, s, GpuSchedule::kMegakernel);
  FrameOutput b = gpu_render(scene, s, GpuSchedule::kMegakernel);
  ASSERT_EQ(a.image.data.size(), b.image.data.size());
  EXPECT_EQ(std::memcmp(a.image.data.data(), b.image.data.data(), a.image.data.size() * 4), 0);
  ASSERT_EQ(a.stages.samples.size(), b.stages.samples.size());
  size_t diff = 0;
  for (size_t i = 0; i < a.stages.samples.size(); ++i)
    diff += std::memcmp(&a.stages.samples[i], &b.stages.samples[i], sizeof(SampleDumpRecord)) != 0;
  EXPECT_EQ(diff, 0u);
  ASSERT_EQ(a.stages.leaves.size(), b.stages.leaves.size());
  for (size_t i = 0; i < a.stages.leaves.size(); ++i)
    EXPECT_TRUE(same_leaf(a.stages.leaves[i], b.stages.leaves[i]));
}

TEST(GpuRenderer, MegakernelEqualsMultipass) {
  REYES_REQUIRE_GPU();
  Scene scene = fixture("teapot.rib", "");
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, true);
  FrameOutput m = gpu_render(scene, s, GpuSchedule::kMegakernel);
  FrameOutput p = gpu_render(scene, s, GpuSchedule::kMultipass);
  std::map<std::string, uint64_t>& tm = m.stats.counters;
  std::map<std::string, uint64_t>& tp = p.stats.counters;
  EXPECT_GT(tp["multipass.split_levels"], 0u);
  EXPECT_EQ(m.stats.grids, p.stats.grids);
  EXPECT_EQ(m.stats.samples_covered, p.stats.samples_covered);
  // Where the schedules part, stage by stage (the two kernels inline the same shared functions;
  // a difference names the stage whose arithmetic the compiler treated differently).
  size_t leaf_diff = m.stages.leaves.size() != p.stages.leaves.size(), p_diff = 0, ci_diff = 0,
         key_diff = 0;
  for (size_t i = 0; !leaf_diff && i < m.stages.leaves.size(); ++i)
    leaf_diff += !same_leaf(m.stages.leaves[i], p.stages.leaves[i]);
  if (m.stages.P.size() == p.stages.P.size())
    for (size_t i = 0; i < m.stages.P.size(); ++i)
      p_diff += m.stages.P[i] != p.stages.P[i] || m.stages.N[i] != p.stages.N[i];
  if (m.stages.Ci.size() == p.stages.Ci.size())
    for (size_t i = 0; i < m.stages.Ci.size(); ++i) ci_diff += m.stages.Ci[i] != p.stages.Ci[i];
  if (m.stages.samples.size() == p.stages.samples.size())
    for (size_t i = 0; i < m.stages.samples.size(); ++i)
      key_diff += m.stages.samples[i].key != p.stages.samples[i].key;
  const ImageDiff d = image_diff(m.image, p.image);
  std::printf(
      "[gpu] megakernel vs multipass: %zu leaves, %zu of %zu grid values (P, N), %zu of %zu "
      "shaded colours, %zu of %zu sample keys differ; image max %.3g mean %.3g\n",
      leaf_diff, p_diff, m.stages.P.size(), ci_diff, m.stages.Ci.size(), key_diff,
      m.stages.samples.size(), d.max_abs, d.mean_abs);
  EXPECT_EQ(leaf_diff, 0u);
  EXPECT_EQ(p_diff, 0u);
  EXPECT_EQ(ci_diff, 0u);
  EXPECT_EQ(key_diff, 0u);
  ASSERT_EQ(m.image.data.size(), p.image.data.size());
  EXPECT_EQ(std::memcmp(m.image.data.data(), p.image.data.data(), m.image.data.size() * 4), 0);
  // The megakernel's per-procedure counters add up.
  EXPECT_EQ(tm["split.popped"], tm["split.pushed"] + scene.primitives.size());
  EXPECT_EQ(tm["dice.popped"], tm["dice.pushed"]);
  EXPECT_EQ(tm["sample.popped"], tm["sample.pushed"]);
  EXPECT_EQ(tm["sample.popped"], m.stats.grids);
  EXPECT_GT(tm["queue.split.high_water"], 0u);
}

TEST(GpuRenderer, OverflowRerunsWithLargerQueues) {
  REYES_REQUIRE_GPU();
  Scene scene = fixture("teapot.rib", "");
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, false);
  for (GpuSchedule schedule : {GpuSchedule::kMegakernel, GpuSchedule::kMultipass}) {
    FrameOutput normal = gpu_render(scene, s, schedule);
    FrameOutput small = gpu_render(scene, s, schedule, 64);
    EXPECT_GT(small.stats.counters["attempts"], 1u);
    ASSERT_EQ(normal.image.data.size(), small.image.data.size());
    EXPECT_EQ(std::memcmp(normal.image.data.data(), small.image.data.data(),
                          normal.image.data.size() * 4),
              0);
    EXPECT_EQ(normal.stats.grids, small.stats.grids);
  }
}

// Every channel of `test` against `ref`: R G B A as they are; the moment sums as per-sample
// means (sum / count, sumsq / count); Z relative, where both pixels are covered; count exactly.
struct ChannelDiff {
  double mean_abs = 0, max_abs = 0, frac_over = 0;
  size_t z_pattern_mismatch = 0;  // Z only: covered in one, empty in the other
};

ChannelDiff channel_diff(const Image& test, const Image& ref, const std::string& name) {
  ChannelDiff d;
  const int c = ref.channel_index(name), tc = test.channel_index(name);
  const int count = ref.channel_index("count");
  EXPECT_GE(c, 0) << name;
  EXPECT_EQ(tc, c) << name;
  if (c < 0 || tc != c) return d;
  const bool moment = name.find(".sum") != std::string::npos;
  const bool z = name == "Z";
  size_t over = 0, n = 0;
  for (int y = 0; y < ref.height; ++y)
    for (int x = 0; x < ref.width; ++x) {
      double a = test.at(x, y, c), b = ref.at(x, y, c);
      if (z) {
        const bool ea = a == 3.40282347e38, eb = b == 3.40282347e38;
        if (ea != eb) ++d.z_pattern_mismatch;
        if (ea || eb) continue;
        const double e = std::fabs(a - b) / std::max(std::fabs(b), 1e-30);
        d.max_abs = std::max(d.max_abs, e);
        d.mean_abs += e;
        over += e > 1e-4;
        ++n;
        continue;
      }
      if (moment) {
        a /= std::max(1.0, double(test.at(x, y, count)));
        b /= std::max(1.0, double(ref.at(x, y, count)));
      }
      const double e = std::fabs(a - b);
      d.max_abs = std::max(d.max_abs, e);
      d.mean_abs += e;
      over += e > 0.02;
      ++n;
    }
  d.mean_abs /= double(std::max<size_t>(n, 1));
  d.frac_over = double(over) / double(std::max<size_t>(n, 1));
  return d;
}

// The GPU's image equals the reference's in every channel it writes, under a non-trivial
// Exposure (which the moments must include: they are moments of the values the image shows).
TEST(GpuRenderer, EveryChannelMatchesReferenceUnderExposure) {
  REYES_REQUIRE_GPU();
  Scene scene = fixture("sphere.rib", "");
  scene.options.exposure_gain = 1.7f;
  scene.options.exposure_gamma = 2.2f;
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, false);
  s.moments = true;
  const FrameOutput ref = cpu_render(scene, s);
  for (GpuSchedule schedule : {GpuSchedule::kMegakernel, GpuSchedule::kMultipass}) {
    SCOPED_TRACE(schedule_label(schedule));
    const FrameOutput g = gpu_render(scene, s, schedule);
    ASSERT_EQ(g.image.channels, ref.image.channels);
    ASSERT_EQ(ref.image.channels.size(), 12u);
    for (const std::string& name : ref.image.channels) {
      SCOPED_TRACE(name);
      const ChannelDiff d = channel_diff(g.image, ref.image, name);
      if (name == "count") {
        EXPECT_EQ(d.max_abs, 0.0);
      } else if (name == "Z") {
        EXPECT_LE(d.z_pattern_mismatch, size_t(ref.image.width));  // edge pixels only
        EXPECT_LT(d.frac_over, 0.005) << "max " << d.max_abs;
      } else {
        EXPECT_LT(d.mean_abs, 2e-3) << "max " << d.max_abs;
        EXPECT_LT(d.frac_over, 0.005) << "max " << d.max_abs;
      }
      if (gpu_verification_build() && name != "Z") {
        EXPECT_LT(d.max_abs, 1e-4) << "mean " << d.mean_abs;
      }
    }
  }
}

// The kernel variants that GPU settings choose (resolve pass, filter, position table,
// megakernel occupancy) change how the work is done, never the result: every image and every
// stage record equals the default's bit for bit.
TEST(GpuRenderer, KernelVariantsGiveTheDefaultsImageAndStages) {
  REYES_REQUIRE_GPU();
  for (const char* res : {"640x360", "320x240"}) {
    SCOPED_TRACE(res);
    Scene scene = fixture("teapot.rib", res, 16);
    for (Rasterizer r : {Rasterizer::kBoundingBox, Rasterizer::kNearest}) {
      SCOPED_TRACE(rasterizer_name(r));
      RenderSettings s = settings_with(r, true);
      s.moments = true;
      s.backend = Backend::kGpu;
      const FrameOutput base = render_frame(scene, s);
      std::vector<GpuSettings> variants(5);
      variants[0].resolve = GpuResolve::kRaster;
      variants[1].filter = GpuFilter::kDirect;
      variants[2].sample_table = false;
      variants[3].megakernel_min_blocks = 2;
      variants[4].megakernel_min_blocks = 4;
      for (const GpuSettings& v : variants) {
        SCOPED_TRACE(gpu_settings_text(v));
        RenderSettings sv = s;
        sv.gpu = v;
        const FrameOutput o = render_frame(scene, sv);
        ASSERT_EQ(o.image.data.size(), base.image.data.size());
        EXPECT_EQ(
            std::memcmp(o.image.data.data(), base.image.data.data(), base.image.data.size() * 4),
            0);
        ASSERT_EQ(o.stages.samples.size(), base.stages.samples.size());
        size_t diff = 0;
        for (size_t i = 0; i < base.stages.samples.size(); ++i)
          diff += std::memcmp(&o.stages.samples[i], &base.stages.samples[i],
                              sizeof(SampleDumpRecord)) != 0;
        EXPECT_EQ(diff, 0u);
        EXPECT_EQ(o.stages.P, base.stages.P);
        EXPECT_EQ(o.stages.Ci, base.stages.Ci);
        ASSERT_EQ(o.stages.leaves.size(), base.stages.leaves.size());
        for (size_t i = 0; i < base.stages.leaves.size(); ++i)
          EXPECT_TRUE(same_leaf(o.stages.leaves[i], base.stages.leaves[i]));
      }
    }
  }
}

TEST(GpuRenderer, NoNaNsAndSensibleStatsAtLargeResolution) {
  REYES_REQUIRE_GPU();
  Scene scene = fixture("teapot.rib", "1920x1080", 16);
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, false);
  FrameOutput g = gpu_render(scene, s, GpuSchedule::kMegakernel);
  for (float v : g.image.data) ASSERT_TRUE(std::isfinite(v) || v == 3.40282347e38f);
  EXPECT_GT(g.stats.micropolygons, 100000u);
  EXPECT_GT(g.stats.samples_covered, 0u);
  EXPECT_GT(g.stats.frame_ms, 0.0);
  std::printf("[gpu] %s teapot 1920x1080 16spp: %.3f ms, %llu micropolygons\n",
              g.stats.device.c_str(), g.stats.frame_ms, (unsigned long long)g.stats.micropolygons);
}

}  // namespace
}  // namespace reyes
