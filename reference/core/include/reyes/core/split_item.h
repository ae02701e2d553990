// One step of Bound/Split for one work item, written once for both backends: the root item of
// a primitive, the decision, the leaf record of an item that stops here, and the two children
// of an item that is split. Each backend keeps only its loop (a stack per primitive on the CPU,
// queues on the GPU) and where it writes the results.
#pragma once

#include <cstdint>

#include "reyes/core/bezier.h"
#include "reyes/core/crack_free.h"
#include "reyes/core/records.h"
#include "reyes/core/split_decision.h"

namespace reyes {

// The root of primitive prim_id, from its control points at each motion key (with its edges'
// levels when dicing crack-free).
template <int K, typename T>
REYES_HD PatchItem<T, K> root_work_item(const BezierPatch<T>* keys, uint32_t prim_id,
                                        const SplitParams<T>& params) {
  PatchItem<T, K> root;
  for (int k = 0; k < K; ++k) root.keys[k] = keys[k];
  root.prim_id = prim_id;
  root.u0 = 0, root.u1 = 1, root.v0 = 0, root.v1 = 1;
  root.depth = 0;
  root.eye_splits = 0;
  for (int e = 0; e < 4; ++e) root.edge_level[e] = 0;
  if (params.crack_free) set_root_edge_levels(root, params);
  return root;
}

// The bound decision of an item (every motion key, the lens, its primitive's camera-space
// displacement bound).
template <typename T, int K>
REYES_HDI BoundDecision<T> decide_item(const PatchItem<T, K>& item, const SplitParams<T>& params,
                                       T displacement_bound = T(0)) {
  return decide_bound_keys<K>(item.keys, item.depth, item.eye_splits, params,
                              params.crack_free ? item.edge_level : nullptr, displacement_bound);
}

// The item ends the branch: diced, culled, or dropped after too many eye splits.
REYES_HDI bool is_leaf_action(BoundAction a) {
  return a == BoundAction::kDice || a == BoundAction::kCullFrustum ||
         a == BoundAction::kEyeSplitDrop;
}
REYES_HDI bool is_eye_split(BoundAction a) {
  return a == BoundAction::kEyeSplitU || a == BoundAction::kEyeSplitV;
}
REYES_HDI bool splits_in_u(BoundAction a) {
  return a == BoundAction::kSplitU || a == BoundAction::kEyeSplitU;
}

// The leaf record of an item whose decision is a leaf action.
template <typename T, int K>
REYES_HDI LeafRecord make_leaf_record(const PatchItem<T, K>& item, const BoundDecision<T>& d) {
  LeafRecord r;
  r.prim_id = item.prim_id;
  r.u0 = item.u0, r.u1 = item.u1, r.v0 = item.v0, r.v1 = item.v1;
  r.depth = uint16_t(item.depth);
  r.eye_splits = uint8_t(item.eye_splits);
  r.nu = r.nv = 0;
  r.forced = 0;
  r.reserved = 0;
  r.metric_u = float(d.metric_u);
  r.metric_v = float(d.metric_v);
  switch (d.action) {
    case BoundAction::kDice:
      r.outcome = uint8_t(LeafOutcome::kDiced);
      r.nu = uint16_t(d.nu);
      r.nv = uint16_t(d.nv);
      r.forced = d.forced ? 1 : 0;
      break;
    case BoundAction::kEyeSplitDrop:
      r.outcome = uint8_t(LeafOutcome::kEyeSplitDropped);
      break;
    default:
      r.outcome = uint8_t(LeafOutcome::kCulledFrustum);
      break;
  }
  return r;
}

// Everything of child `which` (0: the lower half, 1: the upper) but its control points: the
// halved uv range (dyadic, so exact in float), one more split, one more eye split if it is one.
template <typename T, int K>
REYES_HDI void set_child_bookkeeping(const PatchItem<T, K>& parent, BoundAction action, int which,
                                     PatchItem<T, K>& child) {
  child.prim_id = parent.prim_id;
  child.u0 = parent.u0, child.u1 = parent.u1, child.v0 = parent.v0, child.v1 = parent.v1;
  if (splits_in_u(action)) {
    const float um = (parent.u0 + parent.u1) * 0.5f;
    if (which == 0)
      child.u1 = um;
    else
      child.u0 = um;
  } else {
    const float vm = (parent.v0 + parent.v1) * 0.5f;
    if (which == 0)
      child.v1 = vm;
    else
      child.v0 = vm;
  }
  child.depth = uint16_t(parent.depth + 1);
  child.eye_splits = is_eye_split(action) ? uint16_t(parent.eye_splits + 1) : parent.eye_splits;
}

// The edge levels of both children (crack-free dicing; zero otherwise). `seam`: the curve the
// split makes, at each key (4 points per key: the lower child's right or top boundary).
template <typename T, int K>
REYES_HD void set_children_edge_levels(const PatchItem<T, K>& item, BoundAction action,
                                       const Vec3<T>* seam, const SplitParams<T>& params,
                                       PatchItem<T, K>* lo, PatchItem<T, K>* hi) {
  const int seam_level = params.crack_free ? edge_level_of_curve<K>(seam, params) : 0;
  for (int which = 0; which < 2; ++which) {
    PatchItem<T, K>* child = which == 0 ? lo : hi;
    if (!child) continue;
    if (params.crack_free)
      set_child_edge_levels(item, splits_in_u(action), which, seam_level, *child);
    else
      for (int e = 0; e < 4; ++e) child->edge_level[e] = 0;
  }
}

// Both children of an item whose decision is a split (control points by de Casteljau, every
// motion key the same way).
template <typename T, int K>
REYES_HD void split_work_item(const PatchItem<T, K>& item, BoundAction action,
                              const SplitParams<T>& params, PatchItem<T, K>& lo,
                              PatchItem<T, K>& hi) {
  for (int k = 0; k < K; ++k)
    split_patch(item.keys[k], splits_in_u(action), lo.keys[k], hi.keys[k]);
  set_child_bookkeeping(item, action, 0, lo);
  set_child_bookkeeping(item, action, 1, hi);
  Vec3<T> seam[4 * K];
  for (int k = 0; k < K; ++k) seam_curve(lo.keys[k], splits_in_u(action), k, seam);
  set_children_edge_levels(item, action, seam, params, &lo, &hi);
}

}  // namespace reyes
