// dump-diff: ULP distances, identical dumps, explained split divergences, exit statuses.
#include "reyes/compare/dump_diff.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "reyes/compare/exit_codes.h"
#include "scratch_dir.h"

namespace reyes {
namespace {

TEST(DumpDiff, UlpDistance) {
  EXPECT_EQ(ulp_distance(1.0, 1.0, true), 0);
  EXPECT_EQ(ulp_distance(1.0, double(std::nextafter(1.0f, 2.0f)), true), 1);
  EXPECT_EQ(ulp_distance(1.0, std::nextafter(1.0, 2.0), false), 1);
  EXPECT_EQ(ulp_distance(0.0, -0.0, true), 0);
  // Across zero: the smallest denormals on both sides are 2 ulps apart.
  EXPECT_EQ(
      ulp_distance(double(std::nextafter(0.0f, 1.0f)), double(std::nextafter(0.0f, -1.0f)), true),
      2);
}

StageData tiny() {
  StageData d;
  d.info.width = d.info.height = 1;
  d.info.sampler.strata_x = d.info.sampler.strata_y = 1;
  d.info.grid_size = 4;
  LeafRecord l{};
  l.prim_id = 0;
  l.u0 = 0, l.u1 = 1, l.v0 = 0, l.v1 = 1;
  l.outcome = uint8_t(LeafOutcome::kCulledFrustum);
  d.leaves.push_back(l);
  SampleDumpRecord s{};
  s.key = kEmptyKey;
  s.grid = s.mp = ~0u;
  d.samples.push_back(s);
  return d;
}

TEST(DumpDiff, IdenticalIsEqual) {
  const StageData a = tiny();
  const DumpDiffResult r = diff_dumps(a, a);
  EXPECT_EQ(r.status, DumpDiffStatus::kEqual);
  EXPECT_EQ(r.exit_status(), 0);
}

// One side diced [0,1]^2 at 2x2 with a metric a hair under 2 (ceil flips within 1e-5);
// the other split it in u into two leaves. Same area: explained.
TEST(DumpDiff, SplitNearThresholdIsExplained) {
  StageData a = tiny(), b = tiny();
  a.leaves[0].outcome = uint8_t(LeafOutcome::kCulledFrustum);
  a.leaves[0].metric_u = 2.0000001f;  // ceil 3 -> 3*2 = 6 > 4: split; but 2 -> 4 dices
  a.leaves[0].metric_v = 2.0f;
  a.leaves[0].outcome = uint8_t(LeafOutcome::kDiced);
  LeafRecord c0 = a.leaves[0], c1 = a.leaves[0];
  c0.u1 = 0.5f;
  c1.u0 = 0.5f;
  b.leaves = {c0, c1};
  DumpDiffResult r = diff_dumps(a, b);
  ASSERT_EQ(r.leaves.regions.size(), 1u);
  EXPECT_TRUE(r.leaves.regions[0].explained) << r.leaves.regions[0].reason;
  EXPECT_EQ(r.leaves.status, DumpDiffStatus::kExplained);
  EXPECT_EQ(r.exit_status(), 1);
  // Far from the threshold: a failure.
  a.leaves[0].metric_u = 1.5f;  // 2 x 2 = 4 <= 4 however either metric is perturbed
  a.leaves[0].metric_v = 1.5f;
  r = diff_dumps(a, b);
  EXPECT_FALSE(r.leaves.regions[0].explained);
  EXPECT_EQ(r.exit_status(), 2);
}

TEST(DumpDiff, CommandExitStatuses) {
  const std::string bin = REYES_BIN;
  const test::ScratchDir scratch;
  const std::string missing = scratch.file("no_such_dump");
  int rc = std::system((bin + " dump-diff " + missing + " " + missing + " -q").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), kExitNoInput);
  // A directory that is not a dump is invalid input.
  rc = std::system((bin + " dump-diff " + scratch.str() + " " + missing + " -q").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), kExitBadInput);
  const std::string d = scratch.file("dd_flat");
  const std::string render = bin + " render " + REYES_FIXTURES_DIR +
                             "/flat_patch.rib --resolution 64x64 --spp 1 -q -o " + d +
                             ".exr --dump " + d;
  ASSERT_EQ(std::system(render.c_str()), 0);
  rc = std::system(
      (bin + " dump-diff " + d + " " + d + " -q --json " + d + ".json --map " + d + "_map.exr")
          .c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 0);
  rc = std::system((bin + " oracle " + d + " -q").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 0);
}

}  // namespace
}  // namespace reyes
