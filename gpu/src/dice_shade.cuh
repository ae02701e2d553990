// Dice + Shade on the device: one warp per grid, lanes over its vertices, for both schedules.
// The per-vertex work is the shared one (dice_vertex, make_raster_vertex,
// micropolygon_front_facing, make_shading_point, shade_vertex); the GPU's own is the grid
// pool slot, the warp vote of the Sides-1 cull and the counters.
#pragma once

#include "device_frame.cuh"
#include "reyes/core/dice.h"
#include "reyes/core/grid.h"
#include "reyes/core/primitive_variables.h"
#include "reyes/core/shading.h"
#include "split.cuh"

namespace reyes::gpu::detail {

__device__ __forceinline__ Vec3<float> load_vec3(const float* a, size_t k) {
  return Vec3<float>(a[k * 3], a[k * 3 + 1], a[k * 3 + 2]);
}
__device__ __forceinline__ void store_vec3(float* a, size_t k, const Vec3<float>& v) {
  a[k * 3 + 0] = v.x, a[k * 3 + 1] = v.y, a[k * 3 + 2] = v.z;
}

// Dices, culls (Sides 1, every micropolygon back-facing) and shades one leaf into a new grid
// pool slot. Returns the slot when the grid must be sampled, ~0u otherwise. Every lane calls it
// with the same item. Moving frames also dice the later keys' positions and never cull a whole
// grid (it can turn towards the camera during the shutter or be seen from another lens
// position), as the reference.
template <int K, bool Moving>
__device__ inline unsigned dice_shade_grid(const DeviceFrame& f, const DiceItem<K>& di) {
  const int lane = lane_id();
  const int nu = di.nu, nv = di.nv;
  const unsigned count = grid_vertex_count(nu, nv);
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
  const PatchItem<float, K>& it = di.item;
  const PrimInfo prim = f.prims[it.prim_id];
  const bool flip = (prim.flags & kGridFlipNormal) != 0;
  const bool sides_one = (prim.flags & kGridSidesOne) != 0;
  const unsigned row = unsigned(nu) + 1;
  const bool crack_free = f.params.split.crack_free;
  const BezierPatch<float>* root = f.patches + size_t(it.prim_id) * K;
  DisplacementRef disp;
  if (prim.displacement >= 0) disp.shader = f.displacements + prim.displacement;
  disp.texels = f.texels;
  unsigned outside = 0;
  for (unsigned k = unsigned(lane); k < count; k += 32) {
    const int i = int(k % row), j = int(k / row);
    const DicedVertex<float> dv =
        crack_free ? dice_vertex_crack_free(root[0], it, nu, nv, i, j, flip, disp)
                   : dice_vertex(it.keys[0], it.u0, it.u1, it.v0, it.v1, nu, nv, i, j, flip, disp);
    const unsigned o = vbase + k;
    store_vec3(f.P, o, dv.P);
    store_vec3(f.N, o, dv.N);
    f.u[o] = dv.u;
    f.v[o] = dv.v;
    if (disp.active() && outside_displacement_bound(disp, dv.moved)) ++outside;
    for (int key = 1; key < K; ++key)
      store_vec3(f.P_later, size_t(key - 1) * f.cap.vertices + o,
                 crack_free
                     ? dice_key_position_crack_free(root[key], it, key, nu, nv, i, j, flip, disp)
                     : dice_key_position(it, key, nu, nv, i, j, flip, disp));
  }
  __syncwarp();  // the warp's P writes are visible to its lanes
  if (disp.active()) {
    // Shading normals from the displaced grid (each lane rewrites only its own vertices' N).
    auto load = [&](int i, int j) {
      return load_vec3(f.P, vbase + unsigned(j) * row + unsigned(i));
    };
    for (unsigned k = unsigned(lane); k < count; k += 32) {
      const int i = int(k % row), j = int(k / row);
      store_vec3(f.N, vbase + k,
                 displaced_grid_normal(load, nu, nv, i, j, flip, load_vec3(f.N, vbase + k)));
    }
    const unsigned total = __reduce_add_sync(~0u, outside);
    if (lane == 0 && total)
      atomicAdd(&f.counters[kDisplacedOutsideBound], (unsigned long long)total);
    __syncwarp();
  }
  bool culled = false;
  if (!Moving && sides_one) {
    bool front = false;
    const unsigned mps = grid_micropolygon_count(nu, nv);
    for (unsigned m = unsigned(lane); m < mps && !front; m += 32) {
      uint32_t idx[4];
      micropolygon_corner_indices(nu, m, idx);
      RasterVertex<float> c[4];
      for (int q = 0; q < 4; ++q)
        c[q] = make_raster_vertex(f.params.camera, load_vec3(f.P, vbase + idx[q]));
      front = micropolygon_front_facing(c, flip);
    }
    culled = !__any_sync(~0u, front);
  }
  const uint32_t lh = leaf_hash(it.prim_id, it.u0, it.u1, it.v0, it.v1);
  if (!culled) {
    const Material m = f.materials[prim.material];
    const PrimitiveVariables<float>* vars =
        prim.variables >= 0 ? f.variables + prim.variables : nullptr;
    for (unsigned k = unsigned(lane); k < count; k += 32) {
      const unsigned o = vbase + k;
      store_vec3(f.Ci, o,
                 shade_grid_vertex<float>(m, vars, disp.active(), f.lights, f.params.light_count,
                                          load_vec3(f.P, o), load_vec3(f.N, o), prim.u_range,
                                          prim.v_range, f.u[o], f.v[o], lh, k));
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

}  // namespace reyes::gpu::detail
