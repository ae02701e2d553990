// Bound + Split on the device: one thread per patch item, for both schedules (megakernel and
// multipass). The step itself is the shared one (decide_bound, make_leaf_record,
// split_patch, set_child_bookkeeping in reyes/core/split_item.h); what is the GPU's own is where
// the results go (a leaf array, queue slots) and the warp-aggregated counters.
#pragma once

#include "device_frame.cuh"
#include "reyes/core/split_item.h"

namespace reyes::gpu::detail {

// A leaf to dice: its control points at the frame's K motion keys, the leaf record it belongs
// to and its dice rate.
template <int K>
struct DiceItem {
  PatchItem<float, K> item;
  uint32_t leaf_index;
  uint16_t nu, nv;
};

struct SplitOutcome {
  BoundAction action;
  int children;     // 0 or 2 (lo, hi)
  bool dice;        // emit a dice item
  uint16_t nu, nv;  // dice rate
  unsigned leaf_index;
  // Counters of this item.
  unsigned splits, eye_splits, culled_frustum, eye_dropped, forced;
};

__device__ __forceinline__ void clear_outcome(SplitOutcome& o) {
  o.action = BoundAction::kCullFrustum;
  o.children = 0;
  o.dice = false;
  o.nu = o.nv = 0;
  o.leaf_index = 0;
  o.splits = o.eye_splits = o.culled_frustum = o.eye_dropped = o.forced = 0;
}

// Bounds one item and decides; appends its leaf record when it is a leaf. The children and dice
// items are written afterwards, straight to their queue slots (emit_*), so no patch copies stay
// in registers.
template <int K>
__device__ inline void bound_split_item(const DeviceFrame& f, const PatchItem<float, K>& item,
                                        SplitOutcome& out) {
  clear_outcome(out);
  const BoundDecision<float> d = decide_item(
      item, f.params.split, f.params.displaced ? f.prims[item.prim_id].displacement_bound : 0.0f);
  out.action = d.action;
  if (is_leaf_action(d.action)) {
    out.culled_frustum = d.action == BoundAction::kCullFrustum ? 1 : 0;
    out.eye_dropped = d.action == BoundAction::kEyeSplitDrop ? 1 : 0;
    out.forced = d.action == BoundAction::kDice && d.forced ? 1 : 0;
    const unsigned idx = atomicAdd(&f.q->leaf_count, 1u);
    if (idx >= f.cap.leaves) {
      set_overflow(f, kOverflowLeaves);
      return;
    }
    f.leaves[idx] = make_leaf_record(item, d);
    if (d.action == BoundAction::kDice) {
      out.dice = true;
      out.leaf_index = idx;
      out.nu = uint16_t(d.nu);
      out.nv = uint16_t(d.nv);
    }
    return;
  }
  if (is_eye_split(d.action))
    out.eye_splits = 1;
  else
    out.splits = 1;
  out.children = 2;
}

// The two halves of a split item, written where they go (either pointer may be null: dropped
// after an overflow).
template <int K>
__device__ inline void emit_children(const PatchItem<float, K>& item, const SplitOutcome& o,
                                     const SplitParams<float>& params, PatchItem<float, K>* lo,
                                     PatchItem<float, K>* hi) {
  // The seam's control points (crack-free dicing decides its level from them).
  Vec3<float> seam[4 * K];
  const bool in_u = splits_in_u(o.action);
  for (int k = 0; k < K; ++k) {
    BezierPatch<float> a, b;
    split_patch(item.keys[k], in_u, a, b);
    if (lo) lo->keys[k] = a;
    if (hi) hi->keys[k] = b;
    if (params.crack_free) seam_curve(a, in_u, k, seam);
  }
  if (lo) set_child_bookkeeping(item, o.action, 0, *lo);
  if (hi) set_child_bookkeeping(item, o.action, 1, *hi);
  set_children_edge_levels(item, o.action, seam, params, lo, hi);
}

template <int K>
__device__ inline void emit_dice(const PatchItem<float, K>& item, const SplitOutcome& o,
                                 DiceItem<K>* dst) {
  dst->item = item;
  dst->leaf_index = o.leaf_index;
  dst->nu = o.nu;
  dst->nv = o.nv;
}

// Warp-wide counter update for a batch of split items (every lane calls it).
__device__ inline void count_split_batch(const DeviceFrame& f, bool active, const SplitOutcome& o,
                                         unsigned depth) {
  warp_count(f, kBoundTests, active ? 1u : 0u);
  warp_count(f, kSplits, active ? o.splits : 0u);
  warp_count(f, kEyeSplits, active ? o.eye_splits : 0u);
  warp_count(f, kCulledFrustum, active ? o.culled_frustum : 0u);
  warp_count(f, kEyeSplitDropped, active ? o.eye_dropped : 0u);
  warp_count(f, kForcedDice, active ? o.forced : 0u);
  warp_count_max(f, kMaxSplitDepth, active ? depth : 0u);
}

// The root of primitive prim: its control points at the K keys (prim-major in f.patches).
template <int K>
__device__ inline PatchItem<float, K> root_item(const DeviceFrame& f, uint32_t prim) {
  return root_work_item<K>(f.patches + size_t(prim) * K, prim, f.params.split);
}

// Bytes of one queue item of a frame with `slots` motion key slots (1, 2 or 4): what the
// context allocates per split and dice queue entry.
inline size_t split_item_bytes(int slots) {
  return slots == 1   ? sizeof(PatchItem<float, 1>)
         : slots == 2 ? sizeof(PatchItem<float, 2>)
                      : sizeof(PatchItem<float, 4>);
}
inline size_t dice_item_bytes(int slots) {
  return slots == 1 ? sizeof(DiceItem<1>) : slots == 2 ? sizeof(DiceItem<2>) : sizeof(DiceItem<4>);
}

}  // namespace reyes::gpu::detail
