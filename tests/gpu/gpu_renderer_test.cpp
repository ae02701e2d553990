// The CUDA renderer against the CPU reference, fixture by fixture: leaf sets, grids, coverage,
// winners and images; determinism; megakernel vs multipass; the overflow rerun. Each test
// skips (with the reason) where no CUDA device is present, as on CI.
#include "reyes/gpu/gpu_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>
#include <tuple>

#include "render_cli.h"

namespace reyes {
namespace {

#define REYES_REQUIRE_GPU()                                      \
  do {                                                           \
    std::string reason;                                          \
    if (!gpu::device_available(&reason)) GTEST_SKIP() << reason; \
  } while (0)

Scene fixture(const std::string& name, const std::string& resolution, int spp = 0) {
  RenderCliOptions o;
  o.quiet = true;
  o.resolution = resolution;
  o.spp = spp;
  // The device machine runs a copy of the tree elsewhere: scripts/gpu-run points here.
  const char* dir = std::getenv("REYES_FIXTURES_DIR");
  return load_scene(std::string(dir && *dir ? dir : REYES_FIXTURES_DIR) + "/" + name, o);
}

RenderSettings settings_with(Rasterizer r, bool stage_data) {
  RenderSettings s;
  s.rasterizer = r;
  s.keep_stage_data = stage_data;
  return s;
}

FrameOutput gpu_render(const Scene& scene, const RenderSettings& s, gpu::Schedule schedule,
                       gpu::GpuFrameTimings* t = nullptr, uint32_t initial_capacity = 0) {
  gpu::GpuSettings gs;
  gs.schedule = schedule;
  gs.initial_capacity = initial_capacity;
  return gpu::render_gpu(scene, s, gs, t);
}

struct ImageDiff {
  double max_abs = 0, mean_abs = 0;
  double frac_over = 0;  // fraction of pixels with an RGBA difference over 0.02
};

ImageDiff image_diff(const Image& a, const Image& b) {
  ImageDiff d;
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.channels, b.channels);
  if (a.data.size() != b.data.size()) return d;
  const int nc = a.channel_count();
  size_t over = 0, n = 0;
  for (size_t p = 0; p < size_t(a.width) * a.height; ++p) {
    bool big = false;
    for (int c = 0; c < 4; ++c) {
      double e = std::fabs(double(a.data[p * nc + c]) - double(b.data[p * nc + c]));
      d.max_abs = std::max(d.max_abs, e);
      d.mean_abs += e;
      ++n;
      big = big || e > 0.02;
    }
    over += big;
  }
  d.mean_abs /= double(std::max<size_t>(n, 1));
  d.frac_over = double(over) / double(std::max<size_t>(size_t(a.width) * a.height, 1));
  return d;
}

bool same_leaf(const LeafRecord& a, const LeafRecord& b) {
  return std::memcmp(&a, &b, sizeof(LeafRecord)) == 0;
}

// Leaves present in one set and not the other (by prim id and uv range).
size_t leaf_key_differences(const std::vector<LeafRecord>& a, const std::vector<LeafRecord>& b) {
  using Key = std::tuple<uint32_t, float, float, float, float>;
  std::set<Key> sa, sb;
  for (const LeafRecord& r : a) sa.insert(Key(r.prim_id, r.u0, r.u1, r.v0, r.v1));
  for (const LeafRecord& r : b) sb.insert(Key(r.prim_id, r.u0, r.u1, r.v0, r.v1));
  size_t d = 0;
  for (const Key& k : sa) d += !sb.count(k);
  for (const Key& k : sb) d += !sa.count(k);
  return d;
}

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
  FrameOutput ref = render_cpu(scene, s);
  for (gpu::Schedule schedule : {gpu::Schedule::kMegakernel, gpu::Schedule::kMultipass}) {
    SCOPED_TRACE(schedule == gpu::Schedule::kMegakernel ? "megakernel" : "multipass");
    FrameOutput g = gpu_render(scene, s, schedule);
    EXPECT_EQ(g.stages.info.backend, "gpu");
    EXPECT_EQ(g.stats.patches_in, ref.stats.patches_in);
    EXPECT_EQ(g.stats.samples_total, ref.stats.samples_total);
    ASSERT_EQ(g.stages.samples.size(), ref.stages.samples.size());
    // Canonical order holds.
    for (size_t i = 1; i < g.stages.leaves.size(); ++i)
      ASSERT_TRUE(leaf_less(g.stages.leaves[i - 1], g.stages.leaves[i]));
    if (gpu::verification_build()) {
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
  }
}

INSTANTIATE_TEST_SUITE_P(Fixtures, GpuVsReference,
                         ::testing::Values(Case{"flat_patch.rib", "", Rasterizer::kBoundingBox},
                                           Case{"shared_edge.rib", "", Rasterizer::kBoundingBox},
                                           Case{"sphere.rib", "", Rasterizer::kBoundingBox},
                                           Case{"eye_split.rib", "", Rasterizer::kBoundingBox},
                                           Case{"bspline_mesh.rib", "", Rasterizer::kBoundingBox},
                                           Case{"teapot.rib", "", Rasterizer::kBoundingBox},
                                           Case{"teapot.rib", "320x240", Rasterizer::kNearest},
                                           Case{"sphere.rib", "", Rasterizer::kNearest}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           std::string n = info.param.fixture;
                           n = n.substr(0, n.find('.'));
                           if (info.param.resolution[0])
                             n += std::string("_") + info.param.resolution;
                           n +=
                               info.param.rasterizer == Rasterizer::kNearest ? "_nearest" : "_bbox";
                           for (char& ch : n)
                             if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(GpuRenderer, TwoRunsAreIdentical) {
  REYES_REQUIRE_GPU();
  Scene scene = fixture("teapot.rib", "");
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, true);
  FrameOutput a = gpu_render(scene, s, gpu::Schedule::kMegakernel);
  FrameOutput b = gpu_render(scene, s, gpu::Schedule::kMegakernel);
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
  gpu::GpuFrameTimings tm, tp;
  FrameOutput m = gpu_render(scene, s, gpu::Schedule::kMegakernel, &tm);
  FrameOutput p = gpu_render(scene, s, gpu::Schedule::kMultipass, &tp);
  EXPECT_GT(tp.counters["multipass.split_levels"], 0u);
  EXPECT_EQ(m.stats.grids, p.stats.grids);
  EXPECT_EQ(m.stats.samples_covered, p.stats.samples_covered);
  ASSERT_EQ(m.image.data.size(), p.image.data.size());
  EXPECT_EQ(std::memcmp(m.image.data.data(), p.image.data.data(), m.image.data.size() * 4), 0);
  // The megakernel's per-procedure counters add up.
  EXPECT_EQ(tm.counters["split.popped"], tm.counters["split.pushed"] + scene.primitives.size());
  EXPECT_EQ(tm.counters["dice.popped"], tm.counters["dice.pushed"]);
  EXPECT_EQ(tm.counters["sample.popped"], tm.counters["sample.pushed"]);
  EXPECT_EQ(tm.counters["sample.popped"], m.stats.grids);
  EXPECT_GT(tm.counters["queue.split.high_water"], 0u);
}

TEST(GpuRenderer, OverflowRerunsWithLargerQueues) {
  REYES_REQUIRE_GPU();
  Scene scene = fixture("teapot.rib", "");
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, false);
  for (gpu::Schedule schedule : {gpu::Schedule::kMegakernel, gpu::Schedule::kMultipass}) {
    gpu::GpuFrameTimings t0, t1;
    FrameOutput normal = gpu_render(scene, s, schedule, &t0);
    FrameOutput small = gpu_render(scene, s, schedule, &t1, 64);
    EXPECT_GT(t1.counters["attempts"], 1u);
    ASSERT_EQ(normal.image.data.size(), small.image.data.size());
    EXPECT_EQ(std::memcmp(normal.image.data.data(), small.image.data.data(),
                          normal.image.data.size() * 4),
              0);
    EXPECT_EQ(normal.stats.grids, small.stats.grids);
  }
}

TEST(GpuRenderer, MomentsAndChannelsMatchReference) {
  REYES_REQUIRE_GPU();
  Scene scene = fixture("sphere.rib", "");
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, false);
  s.moments = true;
  FrameOutput ref = render_cpu(scene, s);
  FrameOutput g = gpu_render(scene, s, gpu::Schedule::kMegakernel);
  EXPECT_EQ(g.image.channels, ref.image.channels);
  ImageDiff d = image_diff(g.image, ref.image);
  EXPECT_LT(d.mean_abs, 2e-3);
  // Z: nearest depth, FLT_MAX where empty, in both.
  const int z = ref.image.channel_index("Z");
  ASSERT_GE(z, 0);
  size_t empty_mismatch = 0;
  for (int y = 0; y < ref.image.height; ++y)
    for (int x = 0; x < ref.image.width; ++x)
      empty_mismatch +=
          (ref.image.at(x, y, z) == 3.40282347e38f) != (g.image.at(x, y, z) == 3.40282347e38f);
  EXPECT_LE(empty_mismatch, size_t(ref.image.width));  // edge pixels only
}

TEST(GpuRenderer, NoNaNsAndSensibleStatsAtLargeResolution) {
  REYES_REQUIRE_GPU();
  Scene scene = fixture("teapot.rib", "1920x1080", 16);
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, false);
  gpu::GpuFrameTimings t;
  FrameOutput g = gpu_render(scene, s, gpu::Schedule::kMegakernel, &t);
  for (float v : g.image.data) ASSERT_TRUE(std::isfinite(v) || v == 3.40282347e38f);
  EXPECT_GT(g.stats.micropolygons, 100000u);
  EXPECT_GT(g.stats.samples_covered, 0u);
  EXPECT_GT(t.frame_ms, 0.0);
  std::printf("[gpu] %s teapot 1920x1080 16spp: %.3f ms, %llu micropolygons\n",
              gpu::device_name().c_str(), t.frame_ms, (unsigned long long)g.stats.micropolygons);
}

}  // namespace
}  // namespace reyes
