// Bound and Split: recursive de Casteljau halving until a patch can be diced within the grid
// size, or is culled, or is dropped after too many eye splits.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "stages.h"

namespace reyes::detail {

namespace {

template <typename T>
struct PrimSplit {
  std::vector<LeafRecord> leaves;
  std::vector<DicedLeaf<T>> diced;
  uint64_t bound_tests = 0, splits = 0, eye_splits = 0;
  uint32_t max_depth = 0;
};

LeafRecord make_leaf(uint32_t prim, float u0, float u1, float v0, float v1, int depth,
                     int eye_splits, LeafOutcome outcome) {
  LeafRecord r{};
  r.prim_id = prim;
  r.u0 = u0, r.u1 = u1, r.v0 = v0, r.v1 = v1;
  r.depth = uint16_t(depth);
  r.eye_splits = uint8_t(eye_splits);
  r.outcome = uint8_t(outcome);
  return r;
}

template <typename T>
void split_primitive(const PatchItem<T>& root, const SplitParams<T>& params, PrimSplit<T>& out) {
  // Depth-first with an explicit stack: bounded by max_depth, so no recursion limits.
  std::vector<PatchItem<T>> stack{root};
  while (!stack.empty()) {
    PatchItem<T> item = stack.back();
    stack.pop_back();
    ++out.bound_tests;
    out.max_depth = std::max<uint32_t>(out.max_depth, item.depth);
    BoundDecision<T> d = decide_bound(item.patch, item.depth, item.eye_splits, params);
    auto leaf = [&](LeafOutcome o) {
      LeafRecord r = make_leaf(item.prim_id, item.u0, item.u1, item.v0, item.v1, item.depth,
                               item.eye_splits, o);
      r.metric_u = float(d.metric_u);
      r.metric_v = float(d.metric_v);
      return r;
    };
    switch (d.action) {
      case BoundAction::kCullFrustum:
        out.leaves.push_back(leaf(LeafOutcome::kCulledFrustum));
        break;
      case BoundAction::kEyeSplitDrop:
        out.leaves.push_back(leaf(LeafOutcome::kEyeSplitDropped));
        break;
      case BoundAction::kDice: {
        LeafRecord r = leaf(LeafOutcome::kDiced);
        r.nu = uint16_t(d.nu);
        r.nv = uint16_t(d.nv);
        r.forced = d.forced ? 1 : 0;
        out.leaves.push_back(r);
        out.diced.push_back(DicedLeaf<T>{item, d.nu, d.nv});
        break;
      }
      default: {
        const bool eye = d.action == BoundAction::kEyeSplitU || d.action == BoundAction::kEyeSplitV;
        const bool in_u = d.action == BoundAction::kSplitU || d.action == BoundAction::kEyeSplitU;
        PatchItem<T> lo = item, hi = item;
        split_patch(item.patch, in_u, lo.patch, hi.patch);
        if (in_u) {
          float um = (item.u0 + item.u1) * 0.5f;
          lo.u1 = um;
          hi.u0 = um;
        } else {
          float vm = (item.v0 + item.v1) * 0.5f;
          lo.v1 = vm;
          hi.v0 = vm;
        }
        lo.depth = hi.depth = uint16_t(item.depth + 1);
        if (eye) {
          lo.eye_splits = hi.eye_splits = uint16_t(item.eye_splits + 1);
          ++out.eye_splits;
        } else {
          ++out.splits;
        }
        stack.push_back(hi);
        stack.push_back(lo);
      }
    }
  }
}

}  // namespace

template <typename T>
SplitResult<T> bound_and_split(const Scene& scene, const SplitParams<T>& params,
                               RenderStats& stats) {
  const size_t n = scene.primitives.size();
  std::vector<PrimSplit<T>> per_prim(n);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    PatchItem<T> root;
    root.patch = convert_patch<T>(scene.primitives[i].patch);
    root.prim_id = uint32_t(i);
    root.u0 = 0, root.u1 = 1, root.v0 = 0, root.v1 = 1;
    root.depth = 0;
    root.eye_splits = 0;
    split_primitive(root, params, per_prim[i]);
  });
  SplitResult<T> result;
  for (size_t i = 0; i < n; ++i) {
    PrimSplit<T>& p = per_prim[i];
    // Canonical order within the primitive (the DFS order already depends only on the data,
    // but the canonical order is what dumps promise).
    std::vector<size_t> order(p.leaves.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return leaf_less(p.leaves[a], p.leaves[b]); });
    std::vector<size_t> diced_of_leaf(p.leaves.size(), SIZE_MAX);
    for (size_t k = 0, d = 0; k < p.leaves.size(); ++k)
      if (p.leaves[k].outcome == uint8_t(LeafOutcome::kDiced)) diced_of_leaf[k] = d++;
    for (size_t k : order) {
      if (diced_of_leaf[k] != SIZE_MAX) {
        result.diced_leaf_index.push_back(uint32_t(result.leaves.size()));
        result.diced.push_back(p.diced[diced_of_leaf[k]]);
      }
      result.leaves.push_back(p.leaves[k]);
    }
    stats.bound_tests += p.bound_tests;
    stats.splits += p.splits;
    stats.eye_splits += p.eye_splits;
    stats.max_split_depth = std::max(stats.max_split_depth, p.max_depth);
  }
  for (const LeafRecord& r : result.leaves) {
    if (r.outcome == uint8_t(LeafOutcome::kCulledFrustum)) ++stats.culled_frustum;
    if (r.outcome == uint8_t(LeafOutcome::kEyeSplitDropped)) ++stats.eye_split_dropped;
    if (r.forced) ++stats.forced_dice;
  }
  stats.patches_in = n;
  return result;
}

template SplitResult<float> bound_and_split<float>(const Scene&, const SplitParams<float>&,
                                                   RenderStats&);
template SplitResult<double> bound_and_split<double>(const Scene&, const SplitParams<double>&,
                                                     RenderStats&);

}  // namespace reyes::detail
