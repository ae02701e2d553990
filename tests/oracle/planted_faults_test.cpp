// The checks must be able to fail: faults planted in TEST-ONLY copies of stages (a test-local
// sampler, mutated stage data), never in the product path. Each must be caught by the right
// check, in the right stage and category.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "fixture_render.h"
#include "reyes/compare/dump_diff.h"
#include "reyes/compare/oracle.h"
#include "reyes/core/dice.h"
#include "reyes/core/rasterize.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/io/dump.h"
#include "scratch_dir.h"
#include "test_scenes.h"

namespace reyes {
namespace {

using test::render_fixture;

enum class Fault {
  kNone,
  kBothSidesOwnEdges,
  kReversedDepth,
  // Visibility right, the colour pass's compare reversed: the key stays the nearest, the
  // winner (and its colour) is the farthest micropolygon covering the sample.
  kReversedColourPass,
};

// A test-local copy of the Sample stage's visibility pass over a dump's grids (float, bbox
// rasterizer), with an optional planted fault.
void resample(StageData& d, Fault fault) {
  const FrameInfo& info = d.info;
  const CameraT<float> cam = info.camera.as<float>();
  const float near_clip = float(info.camera.near_clip);
  const float far_clip = float(std::fmin(info.camera.far_clip, 3.0e38));
  const int spp = info.sampler.spp();
  for (SampleDumpRecord& s : d.samples) {
    s.key = kEmptyKey;
    s.grid = s.mp = ~0u;
  }
  std::vector<char> has(d.samples.size(), 0);
  std::vector<uint64_t> farthest(d.samples.size(), 0);
  for (uint32_t g = 0; g < d.grids.size(); ++g) {
    const GridHeader& h = d.grids[g];
    const LeafRecord& leaf = d.leaves[h.leaf_index];
    const uint32_t lh = leaf_hash(leaf.prim_id, leaf.u0, leaf.u1, leaf.v0, leaf.v1);
    const int row = h.nu + 1;
    std::vector<RasterVertex<float>> rv(size_t(row) * (h.nv + 1));
    for (size_t i = 0; i < rv.size(); ++i) {
      const size_t v = h.vertex_offset + i;
      rv[i] = make_raster_vertex(
          cam, Vec3<float>(float(d.P[v * 3]), float(d.P[v * 3 + 1]), float(d.P[v * 3 + 2])));
    }
    const bool sides_one = h.flags & kGridSidesOne, flip = h.flags & kGridFlipNormal;
    for (int j = 0; j < h.nv; ++j)
      for (int i = 0; i < h.nu; ++i) {
        const int base = j * row + i;
        const RasterVertex<float> c[4] = {rv[size_t(base)], rv[size_t(base + 1)],
                                          rv[size_t(base + row + 1)], rv[size_t(base + row)]};
        if (!(c[0].valid && c[1].valid && c[2].valid && c[3].valid)) continue;
        const uint32_t mp = uint32_t(j * h.nu + i);
        const uint32_t id = micropolygon_id(lh, mp);
        for (int tri = 0; tri < 2; ++tri) {
          int idx[3] = {0, tri == 0 ? 1 : 2, tri == 0 ? 2 : 3};
          if (flip) std::swap(idx[1], idx[2]);
          EdgeTriangle t;
          if (!setup_triangle(c[idx[0]].p, c[idx[1]].p, c[idx[2]].p, sides_one, t)) continue;
          if (fault == Fault::kBothSidesOwnEdges) t.bias[0] = t.bias[1] = t.bias[2] = 0;
          const float z3[3] = {c[idx[0]].z, c[idx[1]].z, c[idx[2]].z};
          const int64_t px0 = std::max<int64_t>(0, floor_div_subpixel(t.min_x));
          const int64_t py0 = std::max<int64_t>(0, floor_div_subpixel(t.min_y));
          const int64_t px1 = std::min<int64_t>(info.width - 1, floor_div_subpixel(t.max_x));
          const int64_t py1 = std::min<int64_t>(info.height - 1, floor_div_subpixel(t.max_y));
          for (int64_t py = py0; py <= py1; ++py)
            for (int64_t px = px0; px <= px1; ++px)
              for (int s = 0; s < spp; ++s) {
                int32_t sx, sy;
                sample_position(info.sampler, int(px), int(py), s, sx, sy);
                int64_t e[3];
                if (!triangle_covers(t, sx, sy, e)) continue;
                const float z = interpolate(t, e, z3);
                if (z < near_clip || z > far_clip) continue;
                const uint64_t key = visibility_key(z, id);
                const size_t si = size_t((py * info.width + px) * spp + s);
                SampleDumpRecord& r = d.samples[si];
                if (fault == Fault::kReversedColourPass) {
                  if (!has[si] || key > farthest[si]) {
                    farthest[si] = key;
                    r.grid = g;
                    r.mp = mp;
                  }
                  r.key = has[si] ? std::min(r.key, key) : key;
                  has[si] = 1;
                  continue;
                }
                const bool better =
                    !has[si] || (fault == Fault::kReversedDepth ? key > r.key : key < r.key);
                if (!better) continue;
                has[si] = 1;
                r.key = key;
                r.grid = g;
                r.mp = mp;
              }
        }
      }
  }
  // Reversed depth keeps the largest key; store it as the winner's key as a renderer would.
}

// Samples whose key or winner differ between two sample buffers of the same frame.
size_t differing_samples(const StageData& a, const StageData& b) {
  size_t n = 0;
  for (size_t i = 0; i < a.samples.size(); ++i)
    n += a.samples[i].key != b.samples[i].key || a.samples[i].grid != b.samples[i].grid ||
         a.samples[i].mp != b.samples[i].mp;
  return n;
}

// The test-local sampler reproduces the product's visibility exactly, so a fault planted in
// it is a fault of the sampler, not of the copy.
TEST(PlantedFaults, TestSamplerMatchesTheRenderer) {
  FrameOutput f = render_fixture("shared_edge", "128x128", 4);
  StageData copy = f.stages;
  resample(copy, Fault::kNone);
  EXPECT_EQ(differing_samples(copy, f.stages), 0u);
  EXPECT_EQ(run_oracle(copy).gated_mismatches(), 0u);
}

// (a) A fill rule that gives shared edges to both sides: over-coverage, in the edge band,
// flagged as a fill-rule violation (gated).
TEST(PlantedFaults, BothSidesOwnSharedEdgesIsOverCoverageInTheEdgeBand) {
  FrameOutput f = render_fixture("flat_patch", "256x256", 4);
  const OracleResult clean = run_oracle(f.stages);
  ASSERT_EQ(clean.gated_mismatches(), 0u);
  StageData bad = f.stages;
  resample(bad, Fault::kBothSidesOwnEdges);
  const OracleResult r = run_oracle(bad);
  SCOPED_TRACE(oracle_summary(r));
  const size_t over = size_t(OracleCategory::kOverCoverage);
  EXPECT_GT(r.illegal_winners, 0u);
  EXPECT_GT(r.rule_violations[over], 0u);
  EXPECT_EQ(r.edge_band[over], r.count[over]);  // every one of them in the edge band
  EXPECT_GT(r.gated(OracleCategory::kOverCoverage), 0u);
  EXPECT_EQ(r.gated(OracleCategory::kHole), 0u);
  EXPECT_EQ(r.gated(OracleCategory::kWrongWinner), 0u);
  EXPECT_FALSE(r.pass());
}

// (b) A dropped row of samples: holes, outside the edge band.
TEST(PlantedFaults, DroppedRowIsHoles) {
  FrameOutput f = render_fixture("flat_patch", "256x256", 4);
  StageData bad = f.stages;
  const int y = 128, W = bad.info.width, spp = bad.info.sampler.spp();
  uint64_t dropped = 0;
  for (int i = 0; i < W * spp; ++i) {
    SampleDumpRecord& s = bad.samples[size_t(y) * size_t(W * spp) + size_t(i)];
    dropped += s.key != kEmptyKey;
    s.key = kEmptyKey;
    s.grid = s.mp = ~0u;
  }
  ASSERT_GT(dropped, 100u);
  const OracleResult r = run_oracle(bad);
  SCOPED_TRACE(oracle_summary(r));
  EXPECT_EQ(r.count[size_t(OracleCategory::kHole)], dropped);
  EXPECT_GE(r.gated(OracleCategory::kHole), dropped - 8);  // a few may touch an edge
  EXPECT_EQ(r.gated(OracleCategory::kOverCoverage), 0u);
  EXPECT_EQ(r.gated(OracleCategory::kWrongWinner), 0u);
  // The category map shows the row in red.
  const std::vector<unsigned char> rgb = oracle_category_rgb(r);
  const size_t p = (size_t(y) * size_t(W) + size_t(W / 2)) * 3;
  EXPECT_EQ(rgb[p], 255);
  EXPECT_EQ(rgb[p + 1], 0);
}

// (e) A depth comparison reversed: wrong winners (coverage is unchanged).
TEST(PlantedFaults, ReversedDepthIsWrongWinner) {
  FrameOutput f = render_fixture("teapot", "128x128", 4);
  StageData bad = f.stages;
  resample(bad, Fault::kReversedDepth);
  const OracleResult r = run_oracle(bad);
  SCOPED_TRACE(oracle_summary(r));
  EXPECT_GT(r.gated(OracleCategory::kWrongWinner), 100u);
  EXPECT_EQ(r.gated(OracleCategory::kHole), 0u);
  EXPECT_EQ(r.gated(OracleCategory::kOverCoverage), 0u);
  EXPECT_EQ(r.illegal_winners, 0u);
}

// (g) The colour pass's depth compare reversed: every sample keeps the nearest key but names
// the farthest micropolygon as its winner. Before the oracle checked winners' keys this passed
// as tens of thousands of ungated depth ties; now each is a winner whose key is not its own.
TEST(PlantedFaults, ReversedColourPassIsWrongWinner) {
  FrameOutput f = render_fixture("teapot", "128x128", 4);
  StageData bad = f.stages;
  resample(bad, Fault::kReversedColourPass);
  const size_t moved = differing_samples(bad, f.stages);
  ASSERT_GT(moved, 1000u);
  const OracleResult r = run_oracle(bad);
  SCOPED_TRACE(oracle_summary(r));
  EXPECT_EQ(r.illegal_winners, moved);
  EXPECT_GE(r.gated(OracleCategory::kWrongWinner), moved - moved / 100);
  // None of them hides as a tie.
  EXPECT_LE(r.count[size_t(OracleCategory::kDepthTie)],
            run_oracle(f.stages).count[size_t(OracleCategory::kDepthTie)]);
  EXPECT_FALSE(r.pass());
}

// (h) Two coincident squares (same depth) overlap; a tie-break reversed keeps the larger key.
// Each winner owns its sample with its own key, so only the tie rule can see it: where Embree
// hits the other square, which owns the sample too with the smaller key, the tie is gated.
TEST(PlantedFaults, ReversedTieBreakOnCoincidentSurfacesIsGated) {
  const int W = 48, H = 32;
  Scene scene = test::orthographic_raster_scene(W, H, 2);
  Primitive a, b;
  a.material = b.material = 1;
  a.patch = test::flat_patch(4.3, 3.1, 30.2, 27.7, 5.0);
  b.patch = test::flat_patch(15.6, 6.2, 44.9, 30.4, 5.0);
  scene.primitives = {a, b};
  RenderSettings s;
  s.keep_stage_data = true;
  const FrameOutput f = render_cpu(scene, s);
  const OracleResult clean = run_oracle(f.stages);
  ASSERT_EQ(clean.gated_mismatches(), 0u) << oracle_summary(clean);
  EXPECT_EQ(clean.ties_unexplained, 0u);
  StageData bad = f.stages;
  resample(bad, Fault::kReversedDepth);
  const OracleResult r = run_oracle(bad);
  SCOPED_TRACE(oracle_summary(r));
  EXPECT_EQ(r.illegal_winners, 0u);
  EXPECT_GT(r.gated(OracleCategory::kDepthTie), 50u);
  EXPECT_FALSE(r.pass());
}

// (i) A sample's depth moved by 1% under the same winner: a depth mismatch, gated, and a key
// that is not the winner's own.
TEST(PlantedFaults, MovedDepthIsDepthMismatch) {
  FrameOutput f = render_fixture("sphere", "64x64", 4);
  StageData bad = f.stages;
  size_t moved = 0;
  for (size_t i = 0; i < bad.samples.size(); i += 97) {
    SampleDumpRecord& smp = bad.samples[i];
    if (smp.key == kEmptyKey) continue;
    smp.key = visibility_key(key_depth(smp.key) * 1.01f, uint32_t(smp.key));
    ++moved;
  }
  ASSERT_GT(moved, 10u);
  const OracleResult r = run_oracle(bad);
  SCOPED_TRACE(oracle_summary(r));
  EXPECT_EQ(r.gated(OracleCategory::kDepthMismatch), moved);
  EXPECT_EQ(r.illegal_winners, moved);
  EXPECT_FALSE(r.pass());
}

// Removes leaf `li` (and its grid) from a copy, as if a split child were lost.
StageData lose_leaf(const StageData& in, size_t li) {
  StageData d = in;
  d.leaves.erase(d.leaves.begin() + std::ptrdiff_t(li));
  int64_t removed = -1;
  std::vector<GridHeader> grids;
  for (size_t g = 0; g < in.grids.size(); ++g) {
    GridHeader h = in.grids[g];
    if (h.leaf_index == li) {
      removed = int64_t(g);
      continue;
    }
    if (h.leaf_index > li) --h.leaf_index;
    grids.push_back(h);
  }
  d.grids = grids;
  for (SampleDumpRecord& s : d.samples) {
    if (s.key == kEmptyKey) continue;
    if (int64_t(s.grid) == removed) {
      s.key = kEmptyKey;
      s.grid = s.mp = ~0u;
    } else if (removed >= 0 && int64_t(s.grid) > removed) {
      --s.grid;
    }
  }
  return d;
}

size_t first_diced_leaf(const StageData& d) {
  for (const GridHeader& h : d.grids)
    if (h.nu >= 2 && h.nv >= 2) return h.leaf_index;
  return 0;
}

// (c) A split child lost: dump-diff, leaves stage, uv area lost, not explained.
TEST(PlantedFaults, LostSplitChildIsAnUnexplainedLeafDivergence) {
  FrameOutput f = render_fixture("teapot", "128x128", 4);
  const StageData bad = lose_leaf(f.stages, first_diced_leaf(f.stages));
  const DumpDiffResult r = diff_dumps(f.stages, bad);
  SCOPED_TRACE(dump_diff_summary(r));
  EXPECT_EQ(r.leaves.status, DumpDiffStatus::kFail);
  EXPECT_EQ(r.leaves.only_a, 1u);
  EXPECT_EQ(r.leaves.only_b, 0u);
  ASSERT_EQ(r.leaves.regions.size(), 1u);
  EXPECT_FALSE(r.leaves.regions[0].explained);
  EXPECT_GT(r.leaves.regions[0].area_a, 0.0);
  EXPECT_EQ(r.leaves.regions[0].area_b, 0.0);
  EXPECT_NE(r.leaves.regions[0].reason.find("uv area differs"), std::string::npos);
  EXPECT_EQ(r.grids.status, DumpDiffStatus::kEqual);  // the other grids are untouched
  EXPECT_EQ(r.exit_status(), 2);
}

// (d) A grid vertex moved by 3 ULPs, through a real dump round trip: the grids stage reports
// exactly that vertex and 3 ULPs; within --max-ulps 4 it is explained, with 2 it fails.
TEST(PlantedFaults, VertexMovedByUlpsIsReportedInTheGridStage) {
  FrameOutput f = render_fixture("sphere", "128x128", 4);
  StageData bad = f.stages;
  const size_t v = bad.grids[bad.grids.size() / 2].vertex_offset + 3;
  float x = float(bad.P[v * 3]);
  for (int k = 0; k < 3; ++k) x = std::nextafter(x, 1e30f);
  bad.P[v * 3] = double(x);
  const test::ScratchDir scratch;
  const std::string dir_a = scratch.file("a"), dir_b = scratch.file("b");
  write_dump(dir_a, f.stages, 4);
  write_dump(dir_b, bad, 4);
  const StageData ra = read_dump(dir_a), rb = read_dump(dir_b);
  DumpDiffResult r = diff_dumps(ra, rb);
  SCOPED_TRACE(dump_diff_summary(r));
  EXPECT_EQ(r.leaves.status, DumpDiffStatus::kEqual);
  EXPECT_EQ(r.grids.p_differ, 1u);
  EXPECT_EQ(r.grids.max_p_ulps, 3);
  EXPECT_EQ(r.grids.n_differ, 0u);
  EXPECT_EQ(r.grids.status, DumpDiffStatus::kExplained);
  DumpDiffOptions strict;
  strict.max_ulps = 2;
  r = diff_dumps(ra, rb, strict);
  EXPECT_EQ(r.grids.p_over, 1u);
  EXPECT_EQ(r.grids.status, DumpDiffStatus::kFail);
  EXPECT_EQ(r.exit_status(), 2);
}

// (f) A wrong dice rate: the leaves and grids stages report a nu/nv mismatch for that leaf.
TEST(PlantedFaults, WrongDiceRateIsAGridStageMismatch) {
  FrameOutput f = render_fixture("teapot", "128x128", 4);
  StageData bad = f.stages;
  size_t gi = 0;
  while (gi < bad.grids.size() && bad.grids[gi].nu < 2) ++gi;
  ASSERT_LT(gi, bad.grids.size());
  GridHeader& h = bad.grids[gi];
  // Re-dice at nu - 1 by dropping the last column: new vertices appended at the end.
  const uint32_t new_offset = uint32_t(bad.P.size() / 3);
  for (int j = 0; j <= h.nv; ++j)
    for (int i = 0; i < h.nu; ++i) {
      const size_t v = h.vertex_offset + size_t(j) * (h.nu + 1) + size_t(i);
      for (int c = 0; c < 3; ++c) {
        bad.P.push_back(bad.P[v * 3 + size_t(c)]);
        bad.N.push_back(bad.N[v * 3 + size_t(c)]);
        bad.Ci.push_back(bad.Ci[v * 3 + size_t(c)]);
        bad.Oi.push_back(bad.Oi[v * 3 + size_t(c)]);
      }
      bad.u.push_back(bad.u[v]);
      bad.v.push_back(bad.v[v]);
    }
  h.nu = uint16_t(h.nu - 1);
  h.vertex_offset = new_offset;
  bad.leaves[h.leaf_index].nu = h.nu;
  const DumpDiffResult r = diff_dumps(f.stages, bad);
  SCOPED_TRACE(dump_diff_summary(r));
  // Both stages see it: the leaf records its dice rate, the grid has it.
  EXPECT_EQ(r.leaves.field_mismatch, 1u);
  EXPECT_EQ(r.leaves.outcome_mismatch, 0u);
  EXPECT_TRUE(r.leaves.regions.empty());
  EXPECT_EQ(r.grids.dice_rate_mismatch, 1u);
  EXPECT_EQ(r.grids.status, DumpDiffStatus::kFail);
  EXPECT_EQ(r.exit_status(), 2);
}

}  // namespace
}  // namespace reyes
