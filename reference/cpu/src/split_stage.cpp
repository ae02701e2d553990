// Bound and Split: recursive de Casteljau halving until a patch can be diced within the grid
// size, or is culled, or is dropped after too many eye splits.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "reyes/core/split_item.h"
#include "reyes/frame/resource_limits.h"
#include "stages.h"

namespace reyes::detail {

namespace {

template <typename T, int K>
struct PrimSplit {
  std::vector<LeafRecord> leaves;
  std::vector<DicedLeaf<T, K>> diced;
  uint64_t bound_tests = 0, splits = 0, eye_splits = 0;
  uint32_t max_depth = 0;
};

// The frame's bound tests, shared by every primitive's split: past the limit every split stops
// and the frame is refused (a pathological split tree would exhaust the memory first).
struct WorkItemBudget {
  static constexpr uint64_t kChunk = 64;  // bound tests taken from the shared count at a time
  uint64_t limit;
  std::atomic<uint64_t> used{0};
  std::atomic<bool> exceeded{false};
  std::atomic<uint32_t> first_prim{UINT32_MAX};  // a primitive that was splitting when it ran out
};

template <typename T, int K>
void split_primitive(const PatchItem<T, K>& root, const SplitParams<T>& params,
                     T displacement_bound, WorkItemBudget& budget, PrimSplit<T, K>& out) {
  // Depth-first with an explicit stack: bounded by max_depth, so no recursion limits.
  std::vector<PatchItem<T, K>> stack{root};
  uint64_t granted = 0;
  while (!stack.empty()) {
    if (granted == out.bound_tests) {
      granted += WorkItemBudget::kChunk;
      if (budget.exceeded.load(std::memory_order_relaxed) ||
          budget.used.fetch_add(WorkItemBudget::kChunk, std::memory_order_relaxed) +
                  WorkItemBudget::kChunk >
              budget.limit) {
        uint32_t none = UINT32_MAX;
        budget.first_prim.compare_exchange_strong(none, root.prim_id);
        budget.exceeded.store(true, std::memory_order_relaxed);
        return;
      }
    }
    PatchItem<T, K> item = stack.back();
    stack.pop_back();
    ++out.bound_tests;
    out.max_depth = std::max<uint32_t>(out.max_depth, item.depth);
    const BoundDecision<T> d = decide_item(item, params, displacement_bound);
    if (is_leaf_action(d.action)) {
      out.leaves.push_back(make_leaf_record(item, d));
      if (d.action == BoundAction::kDice) out.diced.push_back(DicedLeaf<T, K>{item, d.nu, d.nv});
      continue;
    }
    PatchItem<T, K> lo, hi;
    split_work_item(item, d.action, params, lo, hi);
    if (is_eye_split(d.action))
      ++out.eye_splits;
    else
      ++out.splits;
    stack.push_back(hi);
    stack.push_back(lo);
  }
}

}  // namespace

template <typename T, int K>
SplitResult<T, K> bound_and_split(const Scene& scene, const FrameMotion& motion,
                                  const SplitParams<T>& params, uint64_t max_work_items,
                                  RenderStats& stats, StageProgress& progress) {
  const size_t n = scene.primitives.size();
  std::vector<PrimSplit<T, K>> per_prim(n);
  WorkItemBudget budget;
  budget.limit = max_work_items;
  std::vector<BezierPatch<T>> roots(n * K);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    const std::vector<BezierPatch<double>> keys = primitive_keys(scene, motion, i);
    BezierPatch<T>* converted = roots.data() + i * K;
    for (int k = 0; k < K; ++k) converted[k] = convert_patch<T>(keys[size_t(k)]);
    const Displacement* disp = primitive_displacement(scene, i);
    split_primitive(root_work_item<K>(converted, uint32_t(i), params), params,
                    disp ? T(disp->bound) : T(0), budget, per_prim[i]);
    progress.advance();
  });
  if (budget.exceeded) {
    const uint32_t prim = budget.first_prim.load();
    throw ResourceLimitExceeded(
        "bound/split: more than " + std::to_string(max_work_items) +
        " work items (bound tests); the split tree is pathological (primitive " +
        std::to_string(prim) + ", RIB line " +
        std::to_string(prim < n ? scene.primitives[prim].source_line : 0) +
        ", was still splitting); raise --shading-rate or lower --resolution, or raise "
        "--max-work-items");
  }
  SplitResult<T, K> result;
  result.crack_free = params.crack_free;
  result.roots = std::move(roots);
  for (size_t i = 0; i < n; ++i) {
    PrimSplit<T, K>& p = per_prim[i];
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

#define REYES_INSTANTIATE_SPLIT(T, K)                                                             \
  template SplitResult<T, K> bound_and_split<T, K>(const Scene&, const FrameMotion&,              \
                                                   const SplitParams<T>&, uint64_t, RenderStats&, \
                                                   StageProgress&);
REYES_INSTANTIATE_SPLIT(float, 1)
REYES_INSTANTIATE_SPLIT(float, 2)
REYES_INSTANTIATE_SPLIT(float, 4)
REYES_INSTANTIATE_SPLIT(double, 1)
REYES_INSTANTIATE_SPLIT(double, 2)
REYES_INSTANTIATE_SPLIT(double, 4)
#undef REYES_INSTANTIATE_SPLIT

}  // namespace reyes::detail
