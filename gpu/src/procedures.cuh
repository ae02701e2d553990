// The Reyes procedures, written once for both schedules (megakernel and multipass). The math
// is the shared headers' (decide_bound, split_patch, dice_vertex, shade_vertex,
// rasterize_micropolygon): only scheduling, memory and atomics are the GPU's own.
#pragma once

#include "device_frame.cuh"
#include "reyes/core/dice.h"
#include "reyes/core/shading.h"

namespace reyes::gpu::detail {

// ---- Bound + Split: one thread per patch item ---------------------------------------------

struct SplitOutcome {
  int children;      // 0 or 2 (lo, hi)
  bool dice;         // emit a dice item
  bool in_u, eye;    // split direction, eye split
  uint16_t nu, nv;   // dice rate
  unsigned leaf_index;
  // Counters of this item.
  unsigned splits, eye_splits, culled_frustum, eye_dropped, forced;
};

__device__ __forceinline__ void clear_outcome(SplitOutcome& o) {
  o.children = 0;
  o.dice = false;
  o.in_u = o.eye = false;
  o.nu = o.nv = 0;
  o.leaf_index = 0;
  o.splits = o.eye_splits = o.culled_frustum = o.eye_dropped = o.forced = 0;
}

// Bounds one item and decides (decide_bound); appends its leaf record when it is a leaf.
// Mirrors split_primitive() of reference/src/pipeline/split_stage.cpp step for step. The
// children and dice items are written afterwards, straight to their queue slots (emit_*), so
// no patch copies stay in registers.
__device__ inline void bound_split_item(const DeviceFrame& f, const PatchItem<float>& item,
                                        SplitOutcome& out) {
  clear_outcome(out);
  BoundDecision<float> d = decide_bound(item.patch, item.depth, item.eye_splits, f.params.split);
  if (d.action == BoundAction::kCullFrustum || d.action == BoundAction::kEyeSplitDrop ||
      d.action == BoundAction::kDice) {
    LeafRecord r;
    r.prim_id = item.prim_id;
    r.u0 = item.u0, r.u1 = item.u1, r.v0 = item.v0, r.v1 = item.v1;
    r.depth = item.depth;
    r.eye_splits = uint8_t(item.eye_splits);
    r.nu = r.nv = 0;
    r.forced = 0;
    r.reserved = 0;
    r.metric_u = d.metric_u;
    r.metric_v = d.metric_v;
    if (d.action == BoundAction::kCullFrustum) {
      r.outcome = uint8_t(LeafOutcome::kCulledFrustum);
      out.culled_frustum = 1;
    } else if (d.action == BoundAction::kEyeSplitDrop) {
      r.outcome = uint8_t(LeafOutcome::kEyeSplitDropped);
      out.eye_dropped = 1;
    } else {
      r.outcome = uint8_t(LeafOutcome::kDiced);
      r.nu = uint16_t(d.nu);
      r.nv = uint16_t(d.nv);
      r.forced = d.forced ? 1 : 0;
      out.forced = d.forced ? 1 : 0;
    }
    unsigned idx = atomicAdd(&f.q->leaf_count, 1u);
    if (idx >= f.cap.leaves) {
      set_overflow(f, kOverflowLeaves);
      return;
    }
    f.leaves[idx] = r;
    if (d.action == BoundAction::kDice) {
      out.dice = true;
      out.leaf_index = idx;
      out.nu = uint16_t(d.nu);
      out.nv = uint16_t(d.nv);
    }
    return;
  }
  out.eye = d.action == BoundAction::kEyeSplitU || d.action == BoundAction::kEyeSplitV;
  out.in_u = d.action == BoundAction::kSplitU || d.action == BoundAction::kEyeSplitU;
  if (out.eye)
    out.eye_splits = 1;
  else
    out.splits = 1;
  out.children = 2;
}

// The two halves of a split item, written where they go (either pointer may be null: dropped
// after an overflow).
__device__ inline void emit_children(const PatchItem<float>& item, const SplitOutcome& o,
                                     PatchItem<float>* lo, PatchItem<float>* hi) {
  BezierPatch<float> a, b;
  split_patch(item.patch, o.in_u, a, b);
  PatchItem<float>* dst[2] = {lo, hi};
  for (int c = 0; c < 2; ++c) {
    PatchItem<float>* p = dst[c];
    if (!p) continue;
    p->patch = c == 0 ? a : b;
    p->prim_id = item.prim_id;
    p->u0 = item.u0, p->u1 = item.u1, p->v0 = item.v0, p->v1 = item.v1;
    if (o.in_u) {
      float um = (item.u0 + item.u1) * 0.5f;
      if (c == 0) p->u1 = um; else p->u0 = um;
    } else {
      float vm = (item.v0 + item.v1) * 0.5f;
      if (c == 0) p->v1 = vm; else p->v0 = vm;
    }
    p->depth = uint16_t(item.depth + 1);
    p->eye_splits = o.eye ? uint16_t(item.eye_splits + 1) : item.eye_splits;
  }
}

__device__ inline void emit_dice(const PatchItem<float>& item, const SplitOutcome& o,
                                 DiceItem* dst) {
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

__device__ inline PatchItem<float> root_item(const DeviceFrame& f, uint32_t prim) {
  PatchItem<float> root;
  root.patch = f.patches[prim];
  root.prim_id = prim;
  root.u0 = 0, root.u1 = 1, root.v0 = 0, root.v1 = 1;
  root.depth = 0;
  root.eye_splits = 0;
  return root;
}

// ---- Dice + Shade: one warp per grid, lanes over vertices ---------------------------------

// Dices, culls (Sides 1, every micropolygon back-facing) and shades one leaf into a new grid
// pool slot. Returns the slot when the grid must be sampled, ~0u otherwise. Every lane calls it
// with the same item.
__device__ inline unsigned dice_shade_grid(const DeviceFrame& f, const DiceItem& di) {
  const int lane = lane_id();
  const int nu = di.nu, nv = di.nv, row = nu + 1;
  const unsigned count = unsigned(row) * unsigned(nv + 1);
  unsigned slot = 0, vbase = 0;
  if (lane == 0) {
    slot = atomicAdd(&f.q->grid_count, 1u);
    vbase = atomicAdd(&f.q->vertex_count, count);
  }
  slot = __shfl_sync(~0u, slot, 0);
  vbase = __shfl_sync(~0u, vbase, 0);
  if (slot >= f.cap.grids || vbase + count > f.cap.vertices || vbase + count < vbase) {
    if (lane == 0) set_overflow(f, slot >= f.cap.grids ? kOverflowGrids : kOverflowVertices);
    return ~0u;
  }
  const PatchItem<float>& it = di.item;
  const PrimInfo prim = f.prims[it.prim_id];
  const bool flip = (prim.flags & kGridFlipNormal) != 0;
  const bool sides_one = (prim.flags & kGridSidesOne) != 0;
  for (unsigned k = unsigned(lane); k < count; k += 32) {
    const int i = int(k % unsigned(row)), j = int(k / unsigned(row));
    DicedVertex<float> dv = dice_vertex(it.patch, it.u0, it.u1, it.v0, it.v1, nu, nv, i, j, flip);
    const unsigned o = vbase + k;
    f.P[o * 3 + 0] = dv.P.x, f.P[o * 3 + 1] = dv.P.y, f.P[o * 3 + 2] = dv.P.z;
    f.N[o * 3 + 0] = dv.N.x, f.N[o * 3 + 1] = dv.N.y, f.N[o * 3 + 2] = dv.N.z;
    f.u[o] = dv.u;
    f.v[o] = dv.v;
  }
  __syncwarp();  // the warp's P writes are visible to its lanes
  bool culled = false;
  if (sides_one) {
    bool front = false;
    const unsigned mps = unsigned(nu) * unsigned(nv);
    for (unsigned m = unsigned(lane); m < mps && !front; m += 32) {
      const unsigned i = m % unsigned(nu), j = m / unsigned(nu);
      const unsigned base = vbase + j * unsigned(row) + i;
      const unsigned idx[4] = {base, base + 1, base + unsigned(row) + 1, base + unsigned(row)};
      RasterVertex<float> c[4];
      for (int q = 0; q < 4; ++q)
        c[q] = make_raster_vertex(f.params.camera,
                                  Vec3<float>(f.P[idx[q] * 3], f.P[idx[q] * 3 + 1],
                                              f.P[idx[q] * 3 + 2]));
      front = micropolygon_front_facing(c, flip);
    }
    culled = !__any_sync(~0u, front);
  }
  const uint32_t lh = leaf_hash(it.prim_id, it.u0, it.u1, it.v0, it.v1);
  if (!culled) {
    const Material m = f.materials[prim.material];
    for (unsigned k = unsigned(lane); k < count; k += 32) {
      const unsigned o = vbase + k;
      ShadingPoint sp;
      sp.u = prim.u_range[0] + f.u[o] * (prim.u_range[1] - prim.u_range[0]);
      sp.v = prim.v_range[0] + f.v[o] * (prim.v_range[1] - prim.v_range[0]);
      sp.grid_id = lh;
      sp.vertex_id = k;
      Vec3<float> P(f.P[o * 3], f.P[o * 3 + 1], f.P[o * 3 + 2]);
      Vec3<float> N(f.N[o * 3], f.N[o * 3 + 1], f.N[o * 3 + 2]);
      Vec3<float> ci = shade_vertex<float>(m, f.lights, f.params.light_count, P, N, sp);
      f.Ci[o * 3 + 0] = ci.x, f.Ci[o * 3 + 1] = ci.y, f.Ci[o * 3 + 2] = ci.z;
    }
  }
  if (lane == 0) {
    GridRecord g;
    g.leaf_index = di.leaf_index;
    g.prim_id = it.prim_id;
    g.nu = uint16_t(nu);
    g.nv = uint16_t(nv);
    g.vertex_offset = vbase;
    g.flags = prim.flags;
    g.leaf_hash = lh;
    g.culled = culled ? 1u : 0u;
    f.grids[slot] = g;
    if (culled) {
      f.leaves[di.leaf_index].outcome = uint8_t(LeafOutcome::kCulledBackface);
      atomicAdd(&f.counters[kCulledBackface], 1ull);
    } else {
      atomicAdd(&f.counters[kGrids], 1ull);
      atomicAdd(&f.counters[kVertices], (unsigned long long)count);
      atomicAdd(&f.counters[kMicropolygons], (unsigned long long)(nu * nv));
    }
  }
  __syncwarp();
  return culled ? ~0u : slot;
}

// ---- Sample: one warp per grid, lanes over micropolygons ----------------------------------

// Corners of micropolygon m of grid g in raster space; false when outside the guard band.
__device__ __forceinline__ void micropolygon_corners(const DeviceFrame& f, const GridRecord& g,
                                                     unsigned m, RasterVertex<float> c[4],
                                                     unsigned idx[4]) {
  const unsigned row = unsigned(g.nu) + 1;
  const unsigned i = m % unsigned(g.nu), j = m / unsigned(g.nu);
  const unsigned base = j * row + i;
  idx[0] = base, idx[1] = base + 1, idx[2] = base + row + 1, idx[3] = base + row;
  for (int q = 0; q < 4; ++q) {
    const unsigned o = g.vertex_offset + idx[q];
    c[q] = make_raster_vertex(f.params.camera,
                              Vec3<float>(__ldcg(f.P + o * 3), __ldcg(f.P + o * 3 + 1),
                                          __ldcg(f.P + o * 3 + 2)));
  }
}

// Pass 1 (visibility): 64-bit atomic minimum of the (depth, id) key. Every lane calls it.
__device__ inline void sample_grid(const DeviceFrame& f, const GridRecord& g) {
  const unsigned mps = unsigned(g.nu) * unsigned(g.nv);
  const bool sides_one = (g.flags & kGridSidesOne) != 0;
  const bool flip = (g.flags & kGridFlipNormal) != 0;
  unsigned tested = 0, outside = 0;
  for (unsigned m = unsigned(lane_id()); m < mps; m += 32) {
    RasterVertex<float> c[4];
    unsigned idx[4];
    micropolygon_corners(f, g, m, c, idx);
    if (!(c[0].valid && c[1].valid && c[2].valid && c[3].valid)) {
      ++outside;
      continue;
    }
    const uint32_t id = micropolygon_id(g.leaf_hash, m);
    unsigned long long* keys = f.keys;
    auto visit = [&](uint32_t sample, float z, const float*) {
      atomicMin(keys + sample, (unsigned long long)visibility_key(z, id));
    };
    tested += rasterize_micropolygon(f.params.target, c, sides_one, flip, visit);
  }
  warp_count(f, kSamplesTested, tested);
  warp_count(f, kOutsideGuardBand, outside);
}

// Pass 2 (resolve): colour, and the winner when kept, where the micropolygon holds the key.
__device__ inline void resolve_grid(const DeviceFrame& f, const GridRecord& g, unsigned slot) {
  const unsigned mps = unsigned(g.nu) * unsigned(g.nv);
  const bool sides_one = (g.flags & kGridSidesOne) != 0;
  const bool flip = (g.flags & kGridFlipNormal) != 0;
  for (unsigned m = unsigned(lane_id()); m < mps; m += 32) {
    RasterVertex<float> c[4];
    unsigned idx[4];
    micropolygon_corners(f, g, m, c, idx);
    const uint32_t id = micropolygon_id(g.leaf_hash, m);
    auto visit = [&](uint32_t sample, float z, const float* w) {
      if (__ldcg(f.keys + sample) != (unsigned long long)visibility_key(z, id)) return;
      Vec3<float> color;
      for (int q = 0; q < 4; ++q) {
        const unsigned o = g.vertex_offset + idx[q];
        color += Vec3<float>(f.Ci[o * 3], f.Ci[o * 3 + 1], f.Ci[o * 3 + 2]) * w[q];
      }
      f.color[size_t(sample) * 3 + 0] = color.x;
      f.color[size_t(sample) * 3 + 1] = color.y;
      f.color[size_t(sample) * 3 + 2] = color.z;
      if (f.params.keep_winners) {
        f.winner_slot[sample] = slot;
        f.winner_mp[sample] = m;
      }
    };
    rasterize_micropolygon(f.params.target, c, sides_one, flip, visit);
  }
}

}  // namespace reyes::gpu::detail
