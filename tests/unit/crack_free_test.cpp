// Crack-free dicing (reyes/core/crack_free.h): grids that meet along an edge have the same
// vertices on it, bit for bit, whatever each side's interior rate, across split seams (siblings
// and T-junctions between different depths) and across primitives whose boundary control points
// coincide (also when they run in opposite directions). Per-leaf dicing, the old way, does not:
// the last test shows the comparison catches it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

#include "reyes/core/dice.h"
#include "reyes/core/split_item.h"

namespace reyes {
namespace {

using Item = PatchItem<float, 1>;

SplitParams<float> camera_params(bool crack_free = true) {
  SplitParams<float> p;
  p.camera.xres = 400;
  p.camera.yres = 300;
  p.camera.projection = Projection::kPerspective;
  p.camera.inv_tan_half_fov = 1.0f;
  p.camera.screen_left = -4.0f / 3.0f;
  p.camera.screen_right = 4.0f / 3.0f;
  p.camera.near_clip = 0.01f;
  p.micropolygon_side = 1.0f;
  p.crack_free = crack_free;
  return p;
}

// A curved patch in front of the camera (a bump over a tilted square).
BezierPatch<float> curved_patch(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(-0.15f, 0.15f);
  BezierPatch<float> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      p.at(r, c) = Vec3<float>(-1.0f + c * 0.6667f + d(rng), -1.0f + r * 0.6667f + d(rng),
                               4.0f + 0.5f * r + d(rng) * 3);
  return p;
}

struct Bits {
  uint32_t x, y, z;
  bool operator<(const Bits& o) const { return x != o.x ? x < o.x : y != o.y ? y < o.y : z < o.z; }
  bool operator==(const Bits& o) const { return x == o.x && y == o.y && z == o.z; }
};

Bits bits_of(const Vec3<float>& v) {
  Bits b;
  std::memcpy(&b.x, &v.x, 4);
  std::memcpy(&b.y, &v.y, 4);
  std::memcpy(&b.z, &v.z, 4);
  return b;
}

// The distinct vertex positions of one side of a grid of nu x nv micropolygons (crack-free, or
// per-leaf when the item has no levels).
std::vector<Bits> side_vertices(const BezierPatch<float>& root, const Item& item, int nu, int nv,
                                int edge, bool crack_free) {
  std::vector<Bits> out;
  const int n = edge_runs_along_u(edge) ? nu : nv;
  for (int k = 0; k <= n; ++k) {
    const int i = edge == kEdgeBottom || edge == kEdgeTop ? k : (edge == kEdgeLeft ? 0 : nu);
    const int j = edge == kEdgeLeft || edge == kEdgeRight ? k : (edge == kEdgeBottom ? 0 : nv);
    const DicedVertex<float> v =
        crack_free
            ? dice_vertex_crack_free(root, item, nu, nv, i, j, false)
            : dice_vertex(item.keys[0], item.u0, item.u1, item.v0, item.v1, nu, nv, i, j, false);
    out.push_back(bits_of(v.P));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// The smallest rate along each direction a crack-free grid of this item may have.
void min_rates(const Item& it, int& nu, int& nv) {
  nu = std::max(edge_segments(it.edge_level[kEdgeBottom]), edge_segments(it.edge_level[kEdgeTop]));
  nv = std::max(edge_segments(it.edge_level[kEdgeLeft]), edge_segments(it.edge_level[kEdgeRight]));
}

TEST(CrackFree, SiblingsAgreeOnTheirSeamWhateverTheirRates) {
  const SplitParams<float> params = camera_params();
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const BezierPatch<float> root = curved_patch(seed);
    const Item item = root_work_item<1>(&root, 0, params);
    for (BoundAction a : {BoundAction::kSplitU, BoundAction::kSplitV}) {
      Item lo, hi;
      split_work_item(item, a, params, lo, hi);
      const bool in_u = a == BoundAction::kSplitU;
      EXPECT_EQ(lo.edge_level[in_u ? kEdgeRight : kEdgeTop],
                hi.edge_level[in_u ? kEdgeLeft : kEdgeBottom]);
      int lu, lv, hu, hv;
      min_rates(lo, lu, lv);
      min_rates(hi, hu, hv);
      // Different interior rates on the two sides (one odd, one a multiple).
      const auto a_side =
          side_vertices(root, lo, lu + 3, lv + 5, in_u ? kEdgeRight : kEdgeTop, true);
      const auto b_side =
          side_vertices(root, hi, 2 * hu + 1, 3 * hv, in_u ? kEdgeLeft : kEdgeBottom, true);
      EXPECT_EQ(a_side, b_side) << "seed " << seed << (in_u ? " split u" : " split v");
      EXPECT_GE(a_side.size(), 2u);
    }
  }
}

TEST(CrackFree, TJunctionBetweenDepthsHasNoGap) {
  // lo stays whole; hi is split across the seam, and one of its halves again: the three
  // finer edges' vertices are exactly lo's.
  const SplitParams<float> params = camera_params();
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const BezierPatch<float> root = curved_patch(seed);
    const Item item = root_work_item<1>(&root, 0, params);
    Item lo, hi, h0, h1, h10, h11;
    split_work_item(item, BoundAction::kSplitU, params, lo, hi);
    split_work_item(hi, BoundAction::kSplitV, params, h0, h1);
    split_work_item(h1, BoundAction::kSplitV, params, h10, h11);
    int u, v;
    min_rates(lo, u, v);
    const auto coarse = side_vertices(root, lo, u + 2, v + 1, kEdgeRight, true);
    std::vector<Bits> fine;
    for (const Item* it : {&h0, &h10, &h11}) {
      int fu, fv;
      min_rates(*it, fu, fv);
      const auto s = side_vertices(root, *it, fu + 1, fv + 2, kEdgeLeft, true);
      fine.insert(fine.end(), s.begin(), s.end());
    }
    std::sort(fine.begin(), fine.end());
    fine.erase(std::unique(fine.begin(), fine.end()), fine.end());
    EXPECT_EQ(coarse, fine) << "seed " << seed;
  }
}

TEST(CrackFree, SeamFinerThanItsSegmentsStaysOnTheChord) {
  // A seam of one segment (a tiny, far patch) split across twice: the pieces' vertices all lie
  // on the straight segment, and the whole edge's two ends are among them.
  SplitParams<float> params = camera_params();
  params.micropolygon_side = 1000.0f;  // every edge is one segment (level 0)
  const BezierPatch<float> root = curved_patch(3);
  const Item item = root_work_item<1>(&root, 0, params);
  ASSERT_EQ(item.edge_level[kEdgeBottom], 0);
  Item lo, hi, l0, l1;
  split_work_item(item, BoundAction::kSplitU, params, lo, hi);
  split_work_item(lo, BoundAction::kSplitU, params, l0, l1);
  EXPECT_EQ(l0.edge_level[kEdgeBottom], -2);
  const auto whole = side_vertices(root, item, 1, 1, kEdgeBottom, true);
  ASSERT_EQ(whole.size(), 2u);
  std::vector<Bits> pieces;
  for (const Item* it : {&l0, &l1, &hi}) {
    const auto s = side_vertices(root, *it, 3, 2, kEdgeBottom, true);
    pieces.insert(pieces.end(), s.begin(), s.end());
  }
  for (const Bits& w : whole) EXPECT_NE(std::find(pieces.begin(), pieces.end(), w), pieces.end());
  // Every piece vertex is on the chord between the two ends (to float rounding).
  Vec3<float> a, b;
  std::memcpy(&a.x, &whole[0].x, 4), std::memcpy(&a.y, &whole[0].y, 4),
      std::memcpy(&a.z, &whole[0].z, 4);
  std::memcpy(&b.x, &whole[1].x, 4), std::memcpy(&b.y, &whole[1].y, 4),
      std::memcpy(&b.z, &whole[1].z, 4);
  for (const Bits& p : pieces) {
    Vec3<float> q;
    std::memcpy(&q.x, &p.x, 4), std::memcpy(&q.y, &p.y, 4), std::memcpy(&q.z, &p.z, 4);
    const Vec3<float> c = cross(q - a, b - a);
    EXPECT_LT(length(c), 1e-5f * length(b - a) * length(b - a) + 1e-6f);
  }
}

TEST(CrackFree, PrimitivesSharingABoundaryInOppositeDirectionsAgree) {
  const SplitParams<float> params = camera_params();
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const BezierPatch<float> a = curved_patch(seed);
    // b continues a beyond its top edge, with that edge reversed (b's bottom row runs the
    // other way) and b's u running against a's.
    BezierPatch<float> b;
    for (int c = 0; c < 4; ++c) {
      b.at(0, c) = a.at(3, 3 - c);
      for (int r = 1; r < 4; ++r)
        b.at(r, c) = a.at(3, 3 - c) + Vec3<float>(0.0f, 0.3f * r, 0.2f * r);
    }
    const Item ia = root_work_item<1>(&a, 0, params);
    const Item ib = root_work_item<1>(&b, 1, params);
    ASSERT_EQ(ia.edge_level[kEdgeTop], ib.edge_level[kEdgeBottom]);
    // a split twice along the shared edge, b whole: the vertices still agree.
    Item lo, hi;
    split_work_item(ia, BoundAction::kSplitU, params, lo, hi);
    std::vector<Bits> sa;
    for (const Item* it : {&lo, &hi}) {
      int u, v;
      min_rates(*it, u, v);
      const auto s = side_vertices(a, *it, u + 1, v, kEdgeTop, true);
      sa.insert(sa.end(), s.begin(), s.end());
    }
    std::sort(sa.begin(), sa.end());
    sa.erase(std::unique(sa.begin(), sa.end()), sa.end());
    int u, v;
    min_rates(ib, u, v);
    EXPECT_EQ(sa, side_vertices(b, ib, u + 4, v, kEdgeBottom, true)) << "seed " << seed;
  }
}

TEST(CrackFree, GridRateIsAtLeastTheEdgeSegments) {
  const SplitParams<float> params = camera_params();
  const BezierPatch<float> root = curved_patch(9);
  Item item = root_work_item<1>(&root, 0, params);
  item.edge_level[kEdgeTop] = 7;  // a neighbour that needs 128 segments on the top edge
  const BoundDecision<float> d = decide_item(item, params);
  if (d.action == BoundAction::kDice) {
    EXPECT_GE(d.nu, 128);
  } else {
    EXPECT_EQ(d.action, BoundAction::kSplitU);  // splitting in u halves that edge
  }
}

TEST(CrackFree, PerLeafDicingCracksTheSeamTheComparisonFindsIt) {
  // The fault crack-free dicing removes: each side at its own rate. The same comparison as
  // above fails, so it is not a comparison that always passes.
  const SplitParams<float> params = camera_params(false);
  const BezierPatch<float> root = curved_patch(4);
  const Item item = root_work_item<1>(&root, 0, params);
  Item lo, hi;
  split_work_item(item, BoundAction::kSplitU, params, lo, hi);
  EXPECT_NE(side_vertices(root, lo, 7, 9, kEdgeRight, false),
            side_vertices(root, hi, 7, 8, kEdgeLeft, false));
}

}  // namespace
}  // namespace reyes
