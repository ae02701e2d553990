// dump-diff, made to fail field by field: from one real dump (the sphere fixture), a copy that
// differs in exactly one field of one record, written and read back through the dump format,
// must be reported in the right stage with the right count and status, and `reyes dump-diff`
// must exit with that status. One case per field and category docs/verification.md says the
// differ compares.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "fixture_render.h"
#include "reyes/compare/dump_diff.h"
#include "reyes/io/dump.h"
#include "scratch_dir.h"

namespace reyes {
namespace {

StageData render_sphere() {
  return test::render_fixture("sphere", "48x48", 4).stages;
}

size_t first_covered(const StageData& d) {
  for (size_t i = 0; i < d.samples.size(); ++i)
    if (d.samples[i].key != kEmptyKey) return i;
  return 0;
}
size_t first_leaf(const StageData& d, LeafOutcome o) {
  for (size_t i = 0; i < d.leaves.size(); ++i)
    if (d.leaves[i].outcome == uint8_t(o)) return i;
  ADD_FAILURE() << "no leaf with outcome " << int(o);
  return 0;
}
float ulps_up(float v, int n) {
  for (int k = 0; k < n; ++k) v = std::nextafter(v, INFINITY);
  return v;
}

struct FieldCase {
  const char* name;
  std::function<void(StageData&)> mutate;
  std::function<uint64_t(const DumpDiffResult&)> counter;  // must be exactly 1 (or > 0)
  DumpDiffStatus stage_status, overall;
  std::function<DumpDiffStatus(const DumpDiffResult&)> stage;
};

DumpDiffStatus leaves(const DumpDiffResult& r) {
  return r.leaves.status;
}
DumpDiffStatus grids(const DumpDiffResult& r) {
  return r.grids.status;
}
DumpDiffStatus samples(const DumpDiffResult& r) {
  return r.samples.status;
}

std::vector<FieldCase> field_cases() {
  const auto fail = DumpDiffStatus::kFail, explained = DumpDiffStatus::kExplained;
  const auto equal = DumpDiffStatus::kEqual;
  return {
      {"leaf outcome (backface vs frustum cull)",
       [](StageData& d) {
         d.leaves[first_leaf(d, LeafOutcome::kCulledBackface)].outcome =
             uint8_t(LeafOutcome::kCulledFrustum);
       },
       [](const DumpDiffResult& r) { return r.leaves.outcome_mismatch; }, fail, fail, leaves},
      {"leaf split depth",
       [](StageData& d) { d.leaves[first_leaf(d, LeafOutcome::kDiced)].depth += 1; },
       [](const DumpDiffResult& r) { return r.leaves.field_mismatch; }, fail, fail, leaves},
      {"leaf eye-split count",
       [](StageData& d) { d.leaves[first_leaf(d, LeafOutcome::kDiced)].eye_splits += 1; },
       [](const DumpDiffResult& r) { return r.leaves.field_mismatch; }, fail, fail, leaves},
      {"leaf forced flag",
       [](StageData& d) { d.leaves[first_leaf(d, LeafOutcome::kDiced)].forced = 1; },
       [](const DumpDiffResult& r) { return r.leaves.field_mismatch; }, fail, fail, leaves},
      {"leaf split metric (informational)",
       [](StageData& d) { d.leaves[first_leaf(d, LeafOutcome::kDiced)].metric_u *= 1.5f; },
       [](const DumpDiffResult& r) { return r.leaves.metric_differences; }, equal, equal, leaves},
      {"grid flags (Sides, flipped normal)", [](StageData& d) { d.grids[2].flags ^= 2u; },
       [](const DumpDiffResult& r) { return r.grids.flags_mismatch; }, fail, fail, grids},
      {"vertex P by 9 ulps",
       [](StageData& d) {
         const size_t v = d.grids[3].vertex_offset + 1;
         d.P[v * 3 + 1] = ulps_up(float(d.P[v * 3 + 1]), 9);
       },
       [](const DumpDiffResult& r) { return r.grids.p_over; }, fail, fail, grids},
      {"vertex N by 2 ulps (within --max-ulps)",
       [](StageData& d) {
         const size_t v = d.grids[3].vertex_offset + 2;
         d.N[v * 3] = ulps_up(float(d.N[v * 3]), 2);
       },
       [](const DumpDiffResult& r) { return r.grids.n_differ; }, explained, explained, grids},
      {"vertex N by 9 ulps",
       [](StageData& d) {
         const size_t v = d.grids[3].vertex_offset + 2;
         d.N[v * 3 + 2] = ulps_up(float(d.N[v * 3 + 2]), 9);
       },
       [](const DumpDiffResult& r) { return r.grids.n_over; }, fail, fail, grids},
      {"vertex u", [](StageData& d) { d.u[d.grids[4].vertex_offset + 1] += 1e-6f; },
       [](const DumpDiffResult& r) { return r.grids.uv_differ; }, fail, fail, grids},
      {"vertex v", [](StageData& d) { d.v[d.grids[4].vertex_offset + 1] += 1e-6f; },
       [](const DumpDiffResult& r) { return r.grids.uv_differ; }, fail, fail, grids},
      {"vertex Ci beyond the colour tolerance",
       [](StageData& d) { d.Ci[size_t(d.grids[5].vertex_offset) * 3 + 1] += 1e-3f; },
       [](const DumpDiffResult& r) { return r.grids.color_over; }, fail, fail, grids},
      {"vertex Ci within the colour tolerance (equal by the pass rule)",
       [](StageData& d) { d.Ci[size_t(d.grids[5].vertex_offset) * 3 + 1] += 1e-5f; },
       [](const DumpDiffResult& r) { return r.grids.color_differ; }, equal, equal, grids},
      {"vertex Oi", [](StageData& d) { d.Oi[size_t(d.grids[5].vertex_offset) * 3] = 0.5f; },
       [](const DumpDiffResult& r) { return r.grids.opacity_over; }, fail, fail, grids},
      {"sample coverage",
       [](StageData& d) {
         SampleDumpRecord& s = d.samples[first_covered(d)];
         s.key = kEmptyKey;
         s.grid = s.mp = ~0u;
       },
       [](const DumpDiffResult& r) { return r.samples.coverage_a_only; }, fail, fail, samples},
      {"sample winner",
       [](StageData& d) {
         SampleDumpRecord& s = d.samples[first_covered(d)];
         s.mp = s.mp == 0 ? 1 : 0;
       },
       [](const DumpDiffResult& r) { return r.samples.winner_differ; }, fail, fail, samples},
      {"sample winner id (same micropolygon)",
       [](StageData& d) { d.samples[first_covered(d)].key ^= 1u; },
       [](const DumpDiffResult& r) { return r.samples.id_differ; }, fail, fail, samples},
      {"sample depth by 9 ulps",
       [](StageData& d) {
         SampleDumpRecord& s = d.samples[first_covered(d)];
         s.key = visibility_key(ulps_up(key_depth(s.key), 9), uint32_t(s.key));
       },
       [](const DumpDiffResult& r) { return r.samples.depth_over; }, fail, fail, samples},
      {"sample colour", [](StageData& d) { d.samples[first_covered(d)].color[2] += 1e-3f; },
       [](const DumpDiffResult& r) { return r.samples.color_over; }, fail, fail, samples},
  };
}

TEST(DumpDiffFields, EachFieldDifferenceIsReportedInItsStage) {
  const test::ScratchDir dir;
  const StageData base = render_sphere();
  write_dump(dir.file("a"), base, 4);
  const StageData a = read_dump(dir.file("a"));
  int n = 0;
  for (const FieldCase& c : field_cases()) {
    SCOPED_TRACE(c.name);
    StageData changed = base;
    c.mutate(changed);
    const std::string b_dir = dir.file("b" + std::to_string(n++));
    write_dump(b_dir, changed, 4);
    const DumpDiffResult r = diff_dumps(a, read_dump(b_dir));
    SCOPED_TRACE(dump_diff_summary(r));
    EXPECT_GE(c.counter(r), 1u);
    EXPECT_EQ(c.stage(r), c.stage_status);
    EXPECT_EQ(r.status, c.overall);
    // The command agrees (exit status = verdict).
    const int rc = std::system((std::string(REYES_BIN) + " dump-diff " + dir.file("a") + " " +
                                b_dir + " -q > /dev/null 2>&1")
                                   .c_str());
    EXPECT_EQ(WEXITSTATUS(rc), int(c.overall));
  }
  // And nothing is reported between the dump and itself.
  EXPECT_EQ(diff_dumps(a, a).status, DumpDiffStatus::kEqual);
}

// What info.json says about the frame: a different camera is noted (explained, not equal);
// different strata make the sample buffers incomparable (failure).
TEST(DumpDiffFields, FrameInfoDifferences) {
  const StageData a = render_sphere();
  StageData b = a;
  b.info.camera.inv_tan_half_fov *= 1.01;
  DumpDiffResult r = diff_dumps(a, b);
  ASSERT_EQ(r.info_differences.size(), 1u);
  EXPECT_NE(r.info_differences[0].find("camera"), std::string::npos);
  EXPECT_EQ(r.status, DumpDiffStatus::kExplained);
  b = a;
  b.info.sampler.strata_x = 1;
  b.info.sampler.strata_y = 4;
  r = diff_dumps(a, b);
  EXPECT_FALSE(r.samples.comparable);
  EXPECT_EQ(r.status, DumpDiffStatus::kFail);
}

}  // namespace
}  // namespace reyes
