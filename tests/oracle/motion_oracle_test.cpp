// The oracle on moving and defocused frames: every motion-blur and depth-of-field fixture under
// every strategy has no gated mismatch; and faults planted in a TEST-ONLY copy of the moving
// sampler (never in the product path) are caught, each in its category.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>

#include "render_cli.h"
#include "reyes/compare/oracle.h"
#include "reyes/core/grid.h"
#include "reyes/core/rasterize_moving.h"
#include "reyes/cpu/cpu_renderer.h"

namespace reyes {
namespace {

// `fstop` > 0 replaces the fixture's lens aperture.
FrameOutput render(const std::string& fixture, const std::string& res, int spp,
                   TimeLensStrategy strategy, double fstop = 0) {
  RenderCliOptions o;
  o.resolution = res;
  o.spp = spp;
  o.quiet = true;
  Scene scene = load_scene(std::string(REYES_FIXTURES_DIR) + "/" + fixture + ".rib", o);
  if (fstop > 0) {
    scene.options.fstop = fstop;
    update_camera(scene.options);
  }
  RenderSettings s = render_settings_for(o, Backend::kCpu);
  s.time_lens = strategy;
  s.keep_stage_data = true;
  return render_cpu(scene, s);
}

using Case = std::tuple<std::string, TimeLensStrategy>;

class MotionOracle : public ::testing::TestWithParam<Case> {};

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  const char* strategy[] = {"coherent", "random", "repetitive"};
  return std::get<0>(info.param) + "_" + strategy[int(std::get<1>(info.param))];
}

TEST_P(MotionOracle, NoGatedMismatches) {
  const auto& [fixture, strategy] = GetParam();
  const FrameOutput f = render(fixture, "96x96", 9, strategy);
  const OracleResult r = run_oracle(f.stages);
  SCOPED_TRACE(oracle_summary(r));
  ASSERT_TRUE(r.applicable);
  EXPECT_TRUE(r.moving);
  EXPECT_GT(f.stats.samples_covered, r.samples / 20);
  EXPECT_GT(r.count[0], r.samples / 2);
  EXPECT_EQ(r.gated_mismatches(), 0u);
  EXPECT_EQ(r.illegal_winners, 0u);
  uint64_t band = 0;
  for (uint64_t b : r.edge_band) band += b;
  EXPECT_LT(band, r.samples / 100);
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, MotionOracle,
    ::testing::Combine(::testing::Values("mb_translate", "mb_spin", "mb_camera", "dof_row",
                                         "mbdof_teapot"),
                       ::testing::Values(TimeLensStrategy::kRandom, TimeLensStrategy::kCoherent,
                                         TimeLensStrategy::kRepetitive)),
    case_name);

enum class Fault { kNone, kLensSignFlipped, kTimeFromWrongKey, kNoCircleOfConfusion };

// A test-local copy of the moving sampler's visibility pass over a dump (float, two keys): the
// whole region of every micropolygon, every sample, with an optional planted fault.
void resample(StageData& d, Fault fault) {
  constexpr int K = 2;
  ASSERT_EQ(d.info.motion_slots(), K);
  const CameraT<float> cam = d.info.camera.as<float>();
  RasterTarget target;
  target.width = d.info.width;
  target.height = d.info.height;
  target.sampler = d.info.sampler;
  target.near_clip = float(d.info.camera.near_clip);
  target.far_clip = float(std::fmin(d.info.camera.far_clip, 3.0e38));
  const int spp = target.sampler.spp();
  for (SampleDumpRecord& s : d.samples) s.key = kEmptyKey, s.grid = s.mp = ~0u;
  for (uint32_t g = 0; g < d.grids.size(); ++g) {
    const GridHeader& h = d.grids[g];
    const LeafRecord& leaf = d.leaves[h.leaf_index];
    const uint32_t lh = leaf_hash(leaf.prim_id, leaf.u0, leaf.u1, leaf.v0, leaf.v1);
    for (uint32_t mp = 0; mp < grid_micropolygon_count(h.nu, h.nv); ++mp) {
      uint32_t idx[4];
      micropolygon_corner_indices(h.nu, mp, idx);
      Vec3<float> P[4][K];
      for (int q = 0; q < 4; ++q)
        for (int k = 0; k < K; ++k) {
          const size_t v = h.vertex_offset + idx[q];
          const double* src = k == 0 ? &d.P[v * 3] : &d.P_later[v * 3];
          P[q][k] = Vec3<float>(float(src[0]), float(src[1]), float(src[2]));
        }
      float x0, y0, x1, y1;
      if (!moving_region<K>(cam, P, x0, y0, x1, y1)) continue;
      if (fault == Fault::kNoCircleOfConfusion) {
        // The bound of the projected keys only: the lens's reach left out.
        CameraT<float> pinhole = cam;
        pinhole.lens_radius = 0;
        moving_region<K>(pinhole, P, x0, y0, x1, y1);
      }
      for (int py = std::max(0, int(std::floor(y0)));
           py <= std::min(target.height - 1, int(std::floor(y1))); ++py)
        for (int px = std::max(0, int(std::floor(x0)));
             px <= std::min(target.width - 1, int(std::floor(x1))); ++px)
          for (int s = 0; s < spp; ++s) {
            const SampleRecord r = make_sample(target.sampler, px, py, s);
            SampleTimeLens tl{r.time, 0, 0};
            concentric_disk(r.lens_u, r.lens_v, tl.lens_x, tl.lens_y);
            if (fault == Fault::kLensSignFlipped) tl.lens_x = -tl.lens_x, tl.lens_y = -tl.lens_y;
            if (fault == Fault::kTimeFromWrongKey) tl.time = 1.0f - tl.time;
            RasterVertex<float> c[4];
            moving_corners<K>(cam, d.info.motion, P, tl, c);
            const size_t si = size_t((py * target.width + px) * spp + s);
            auto visit = [&](float z, const float*) {
              const uint64_t key = visibility_key(z, micropolygon_id(lh, mp));
              if (key < d.samples[si].key) d.samples[si] = {key, g, mp, {0, 0, 0}, 0};
            };
            cover_sample(target, c, (h.flags & kGridSidesOne) != 0,
                         (h.flags & kGridFlipNormal) != 0, r.x, r.y, visit);
          }
    }
  }
}

class MotionFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // A wide aperture (f/0.7: a circle of confusion of about 2 px at 64x64) so that every
    // fault shows in many samples of a small, fast frame.
    frame_ = new FrameOutput(render("mbdof_teapot", "64x64", 4, TimeLensStrategy::kRandom, 0.7));
  }
  static void TearDownTestSuite() { delete frame_; }
  static OracleResult oracle_with(Fault fault) {
    StageData d = frame_->stages;
    resample(d, fault);
    return run_oracle(d);
  }
  static FrameOutput* frame_;
};
FrameOutput* MotionFaults::frame_ = nullptr;

// The copy reproduces the product's visibility exactly, so a planted fault is the sampler's.
TEST_F(MotionFaults, TestSamplerMatchesTheRenderer) {
  StageData d = frame_->stages;
  resample(d, Fault::kNone);
  size_t differ = 0;
  for (size_t i = 0; i < d.samples.size(); ++i)
    differ += d.samples[i].key != frame_->stages.samples[i].key;
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(run_oracle(d).gated_mismatches(), 0u);
}

TEST_F(MotionFaults, LensOffsetWithTheWrongSignIsCaught) {
  const OracleResult r = oracle_with(Fault::kLensSignFlipped);
  SCOPED_TRACE(oracle_summary(r));
  EXPECT_GT(r.gated(OracleCategory::kHole) + r.gated(OracleCategory::kOverCoverage), 100u);
}

TEST_F(MotionFaults, TimeInterpolatedFromTheWrongKeyIsCaught) {
  const OracleResult r = oracle_with(Fault::kTimeFromWrongKey);
  SCOPED_TRACE(oracle_summary(r));
  EXPECT_GT(r.gated(OracleCategory::kHole) + r.gated(OracleCategory::kOverCoverage), 100u);
}

TEST_F(MotionFaults, CircleOfConfusionLeftOutOfTheRegionLeavesHoles) {
  const OracleResult r = oracle_with(Fault::kNoCircleOfConfusion);
  SCOPED_TRACE(oracle_summary(r));
  EXPECT_GT(r.gated(OracleCategory::kHole), 50u);
  EXPECT_EQ(r.gated(OracleCategory::kOverCoverage), 0u);  // it only ever misses samples
}

}  // namespace
}  // namespace reyes
