// The error model keeps its power (docs/verification.md section 7): perturbations planted just
// above float error fail dump-diff, and the same perturbations well inside the bounds pass. A
// CPU float render against a copy of itself perturbed one way at a time: a control point moved
// by 10 times its vertex's bound, a normal turned by 10 times its bound, a vertex colour off by
// 1/255, a sample's depth moved past its bound.
#include <gtest/gtest.h>

#include <cmath>

#include "fixture_render.h"
#include "reyes/compare/dump_diff.h"
#include "reyes/compare/error_bounds.h"
#include "reyes/cpu/cpu_renderer.h"

namespace reyes {
namespace {

struct Rendered {
  Scene scene;
  FrameOutput frame;
};

Rendered render_teapot(double move_x = 0, size_t prim = 0) {
  RenderCliOptions o;
  o.resolution = "128x128";
  o.spp = 4;
  o.quiet = true;
  Rendered r;
  r.scene = load_scene(std::string(REYES_FIXTURES_DIR) + "/teapot.rib", o);
  r.scene.primitives[prim].patch.p[0].x += move_x;
  RenderSettings s = render_settings_for(o, Backend::kCpu);
  s.keep_stage_data = true;
  r.frame = render_cpu(r.scene, s);
  return r;
}

DumpDiffResult model_diff(const StageData& a, const StageData& b, const Scene& scene,
                          const Image* ia = nullptr, const Image* ib = nullptr) {
  DumpDiffOptions o;
  o.model = DiffModel::kBound;
  o.scene = &scene;
  o.image_a = ia;
  o.image_b = ib;
  return diff_dumps(a, b, o);
}

// The vertex of prim `prim` at its parameters (0, 0): corner 0 of the leaf that starts there.
size_t corner_vertex(const StageData& d, uint32_t prim) {
  for (const GridHeader& g : d.grids) {
    const LeafRecord& l = d.leaves[g.leaf_index];
    if (l.prim_id == prim && l.u0 == 0 && l.v0 == 0) return g.vertex_offset;
  }
  ADD_FAILURE() << "prim " << prim << " has no diced corner";
  return 0;
}

// A vertex whose normal and colour are well-conditioned, its colour bound below `max_ci`.
size_t quiet_vertex(const DumpBounds& b, double max_ci) {
  for (size_t v = 0; v < b.vertex.size(); ++v)
    if (!b.vertex[v].ill && b.vertex[v].normal < 1e-3 && b.vertex[v].Ci[0] < max_ci &&
        b.vertex[v].Ci[0] > 0)
      return v;
  ADD_FAILURE() << "no quiet vertex";
  return 0;
}

TEST(ModelPower, ControlPointMovedTenBoundsFailsAndATenthPasses) {
  const Rendered a = render_teapot();
  const DumpBounds b = compute_bounds(a.frame.stages, a.scene);
  const size_t v = corner_vertex(a.frame.stages, 0);
  // The corner vertex is the corner control point (weight 1), in camera space.
  const double bound = b.vertex[v].P[0];
  for (const double factor : {10.0, 0.1}) {
    const Rendered moved = render_teapot(2 * bound * factor);  // both sides' bounds: 2 x bound
    const DumpDiffResult d = model_diff(a.frame.stages, moved.frame.stages, a.scene);
    RecordProperty(factor > 1 ? "ratio_at_10" : "ratio_at_0_1",
                   std::to_string(d.model.P.max_ratio));
    if (factor > 1) {
      EXPECT_EQ(d.grids.status, DumpDiffStatus::kFail);
      EXPECT_GE(d.model.P.beyond, 1u);
      EXPECT_GT(d.model.P.max_ratio, 1.0);
    } else {
      EXPECT_EQ(d.model.P.beyond, 0u) << d.model.P.worst;
      EXPECT_NE(d.grids.status, DumpDiffStatus::kFail);
    }
  }
}

TEST(ModelPower, NormalTurnedTenBoundsFails) {
  const Rendered a = render_teapot();
  const DumpBounds b = compute_bounds(a.frame.stages, a.scene);
  const size_t v = quiet_vertex(b, 1.0);
  StageData c = a.frame.stages;
  const double angle = 2 * 10 * b.vertex[v].normal;  // 10 times the sum of both bounds
  // Turn N about an axis perpendicular to it.
  Vec3d n(c.N[v * 3], c.N[v * 3 + 1], c.N[v * 3 + 2]);
  Vec3d axis = cross(n, Vec3d(0.3, 0.5, 0.8));
  axis = axis * (1 / length(axis));
  const Vec3d turned = n * std::cos(angle) + cross(axis, n) * std::sin(angle);
  for (int k = 0; k < 3; ++k) c.N[v * 3 + k] = turned[k];
  const DumpDiffResult d = model_diff(a.frame.stages, c, a.scene);
  RecordProperty("ratio", std::to_string(d.model.N.max_ratio));
  EXPECT_EQ(d.grids.status, DumpDiffStatus::kFail);
  EXPECT_EQ(d.model.N.beyond, 1u);
  EXPECT_NEAR(d.model.N.max_ratio, 10.0, 0.1);
}

TEST(ModelPower, VertexColourOffByAnEightBitStepFails) {
  const Rendered a = render_teapot();
  const DumpBounds b = compute_bounds(a.frame.stages, a.scene);
  // Where a whole 8-bit step is caught: the vertices whose summed colour bound is below it.
  size_t caught = 0, lit = 0;
  for (const VertexBound& x : b.vertex) {
    if (x.ill) continue;
    ++lit;
    caught += 2 * x.Ci[0] < 1.0 / 255;
  }
  RecordProperty("vertices_where_1_255_is_caught_percent", std::to_string(100.0 * caught / lit));
  EXPECT_GT(double(caught) / double(lit), 0.9);
  const size_t v = quiet_vertex(b, 0.1 / 255);
  StageData c = a.frame.stages;
  c.Ci[v * 3] += 1.0f / 255;
  const DumpDiffResult d = model_diff(a.frame.stages, c, a.scene);
  RecordProperty("ratio", std::to_string(d.model.Ci.max_ratio));
  EXPECT_EQ(d.grids.status, DumpDiffStatus::kFail);
  EXPECT_EQ(d.model.Ci.beyond, 1u);
}

TEST(ModelPower, SampleDepthPastItsBoundFailsAndWithinItPasses) {
  const Rendered a = render_teapot();
  const StageData& s = a.frame.stages;
  const DumpBounds b = compute_bounds(s, a.scene);
  const SampleBounder bounder(s, b, b.u);
  size_t i = 0;
  while (i < s.samples.size() && s.samples[i].key == kEmptyKey) ++i;
  ASSERT_LT(i, s.samples.size());
  const double bound = 2 * bounder.bound(i).depth;
  for (const double factor : {1.5, 0.5}) {
    StageData c = s;
    const float depth = key_depth(c.samples[i].key);
    const float moved = float(depth + factor * bound);
    c.samples[i].key = visibility_key(moved, uint32_t(c.samples[i].key));
    const DumpDiffResult d = model_diff(s, c, a.scene);
    RecordProperty(factor > 1 ? "ratio_at_1_5" : "ratio_at_0_5",
                   std::to_string(d.model.depth.max_ratio));
    if (factor > 1) {
      EXPECT_EQ(d.samples.status, DumpDiffStatus::kFail);
      EXPECT_EQ(d.model.depth.beyond, 1u);
    } else {
      EXPECT_EQ(d.model.depth.beyond, 0u);
      EXPECT_EQ(d.samples.failed, 0u);
    }
  }
}

// The filter stage: one pixel of the image off by an 8-bit step while its samples are the
// same fails; the unchanged image passes with every pixel equal.
TEST(ModelPower, PixelOffByAnEightBitStepFails) {
  const Rendered a = render_teapot();
  const DumpDiffResult same =
      model_diff(a.frame.stages, a.frame.stages, a.scene, &a.frame.image, &a.frame.image);
  EXPECT_EQ(same.model.pixel.compared, 4u * 128 * 128);
  EXPECT_EQ(same.model.pixel.differ, 0u);
  Image changed = a.frame.image;
  changed.at(64, 64, changed.channel_index("G")) += 1.0f / 255;
  const DumpDiffResult d =
      model_diff(a.frame.stages, a.frame.stages, a.scene, &a.frame.image, &changed);
  RecordProperty("ratio", std::to_string(d.model.pixel.max_ratio));
  EXPECT_EQ(d.model.pixel.beyond, 1u);
  EXPECT_EQ(d.status, DumpDiffStatus::kFail);
}

}  // namespace
}  // namespace reyes
