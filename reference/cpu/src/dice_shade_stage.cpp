// Dice (grid vertices with analytic normals; displaced grids get normals from their displaced
// positions), the grid-level backface cull, and Shade.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>

#include "reyes/core/dice.h"
#include "reyes/core/grid.h"
#include "reyes/core/primitive_variables.h"
#include "reyes/core/shading.h"
#include "stages.h"

namespace reyes::detail {

template <typename T, int K>
GridSet<T> dice_grids(const Scene& scene, const SplitResult<T, K>& split, RenderStats& stats,
                      StageProgress& progress) {
  GridSet<T> g;
  g.keys = K;
  const size_t n = split.diced.size();
  g.headers.resize(n);
  g.leaf_hash.resize(n);
  uint32_t offset = 0;
  for (size_t k = 0; k < n; ++k) {
    const DicedLeaf<T, K>& d = split.diced[k];
    const Primitive& prim = scene.primitives[d.item.prim_id];
    GridHeader& h = g.headers[k];
    h.leaf_index = split.diced_leaf_index[k];
    h.prim_id = d.item.prim_id;
    h.nu = uint16_t(d.nu);
    h.nv = uint16_t(d.nv);
    h.vertex_offset = offset;
    h.flags = grid_flags(prim.sides == 1, prim.flip_normal);
    g.leaf_hash[k] = leaf_hash(d.item.prim_id, d.item.u0, d.item.u1, d.item.v0, d.item.v1);
    offset += grid_vertex_count(d.nu, d.nv);
  }
  g.P.resize(offset);
  g.N.resize(offset);
  g.u.resize(offset);
  g.v.resize(offset);
  g.P_later.resize(size_t(K - 1) * offset);
  std::atomic<uint64_t> outside_bound{0};
  tbb::parallel_for(size_t(0), n, [&](size_t k) {
    const DicedLeaf<T, K>& d = split.diced[k];
    const GridHeader& h = g.headers[k];
    const bool flip = (h.flags & kGridFlipNormal) != 0;
    const BezierPatch<T>* root = split.roots.data() + size_t(d.item.prim_id) * K;
    DisplacementRef disp;
    disp.shader = primitive_displacement(scene, d.item.prim_id);
    disp.texels = scene.texels.data();
    uint64_t outside = 0;
    for (int j = 0; j <= d.nv; ++j) {
      for (int i = 0; i <= d.nu; ++i) {
        const DicedVertex<T> dv =
            split.crack_free ? dice_vertex_crack_free(root[0], d.item, d.nu, d.nv, i, j, flip, disp)
                             : dice_vertex(d.item.keys[0], d.item.u0, d.item.u1, d.item.v0,
                                           d.item.v1, d.nu, d.nv, i, j, flip, disp);
        size_t idx = h.vertex_offset + size_t(j * (d.nu + 1) + i);
        g.P[idx] = dv.P;
        g.N[idx] = dv.N;
        g.u[idx] = dv.u;
        g.v[idx] = dv.v;
        if (disp.active() && outside_displacement_bound(disp, float(dv.moved))) ++outside;
        for (int key = 1; key < K; ++key)
          g.P_later[size_t(key - 1) * offset + idx] =
              split.crack_free ? dice_key_position_crack_free(root[key], d.item, key, d.nu, d.nv, i,
                                                              j, flip, disp)
                               : dice_key_position(d.item, key, d.nu, d.nv, i, j, flip, disp);
      }
    }
    if (disp.active()) {
      // Shading normals from the displaced grid (the analytic ones stay where it is degenerate).
      const Vec3<T>* P = g.P.data() + h.vertex_offset;
      const int row = d.nu + 1;
      auto load = [&](int i, int j) { return P[j * row + i]; };
      std::vector<Vec3<T>> N(grid_vertex_count(d.nu, d.nv));
      for (int j = 0; j <= d.nv; ++j)
        for (int i = 0; i <= d.nu; ++i)
          N[size_t(j * row + i)] = displaced_grid_normal(
              load, d.nu, d.nv, i, j, flip, g.N[h.vertex_offset + size_t(j * row + i)]);
      std::copy(N.begin(), N.end(), g.N.begin() + h.vertex_offset);
    }
    if (outside) outside_bound.fetch_add(outside, std::memory_order_relaxed);
    progress.advance();
  });
  stats.displaced_outside_bound += outside_bound.load();
  return g;
}

template <typename T>
void cull_backfacing_grids(const CameraT<T>& camera, GridSet<T>& grids,
                           std::vector<LeafRecord>& leaves, RenderStats& stats) {
  const size_t n = grids.headers.size();
  if (grids.keys != 1) return;  // only static frames cull whole grids (see stages.h)
  std::vector<unsigned char> keep(n, 1);
  tbb::parallel_for(size_t(0), n, [&](size_t k) {
    const GridHeader& h = grids.headers[k];
    if (!(h.flags & kGridSidesOne)) return;
    const bool flip = (h.flags & kGridFlipNormal) != 0;
    for (int j = 0; j < h.nv; ++j) {
      for (int i = 0; i < h.nu; ++i) {
        uint32_t idx[4];
        micropolygon_corner_indices(h.nu, i, j, idx);
        RasterVertex<T> c[4];
        for (int q = 0; q < 4; ++q)
          c[q] = make_raster_vertex(camera, grids.P[h.vertex_offset + idx[q]]);
        if (micropolygon_front_facing(c, flip)) return;
      }
    }
    keep[k] = 0;
  });
  if (std::find(keep.begin(), keep.end(), 0) == keep.end()) return;  // nothing to move
  // Compact, keeping canonical order: the headers and offsets in order, the vertices in
  // parallel.
  GridSet<T> kept;
  std::vector<uint32_t> source;  // each kept grid's old vertex offset
  uint32_t offset = 0;
  for (size_t k = 0; k < n; ++k) {
    GridHeader h = grids.headers[k];
    if (!keep[k]) {
      LeafRecord& leaf = leaves[h.leaf_index];
      leaf.outcome = uint8_t(LeafOutcome::kCulledBackface);
      ++stats.culled_backface;
      continue;
    }
    source.push_back(h.vertex_offset);
    h.vertex_offset = offset;
    kept.headers.push_back(h);
    kept.leaf_hash.push_back(grids.leaf_hash[k]);
    offset += uint32_t(grid_vertex_count(h.nu, h.nv));
  }
  kept.P.resize(offset);
  kept.N.resize(offset);
  kept.u.resize(offset);
  kept.v.resize(offset);
  tbb::parallel_for(size_t(0), kept.headers.size(), [&](size_t g) {
    const GridHeader& h = kept.headers[g];
    const size_t src = source[g], dst = h.vertex_offset, count = grid_vertex_count(h.nu, h.nv);
    std::copy_n(grids.P.begin() + long(src), count, kept.P.begin() + long(dst));
    std::copy_n(grids.N.begin() + long(src), count, kept.N.begin() + long(dst));
    std::copy_n(grids.u.begin() + long(src), count, kept.u.begin() + long(dst));
    std::copy_n(grids.v.begin() + long(src), count, kept.v.begin() + long(dst));
  });
  grids = std::move(kept);
}

template <typename T>
void shade_grids(const Scene& scene, GridSet<T>& g, StageProgress& progress) {
  g.Ci.resize(g.P.size());
  const int light_count = int(scene.lights.size());
  const Light* lights = scene.lights.data();
  std::vector<PrimitiveVariables<T>> variables;
  for (const PrimitiveVariables<double>& v : scene.variables)
    variables.push_back(convert_variables<T>(v));
  tbb::parallel_for(size_t(0), g.headers.size(), [&](size_t k) {
    const GridHeader& h = g.headers[k];
    const Primitive& prim = scene.primitives[h.prim_id];
    const Material& m = scene.materials[size_t(prim.material)];
    const PrimitiveVariables<T>* vars =
        prim.variables >= 0 ? &variables[size_t(prim.variables)] : nullptr;
    const bool displaced = primitive_displacement(scene, h.prim_id) != nullptr;
    const size_t count = grid_vertex_count(h.nu, h.nv);
    for (size_t i = 0; i < count; ++i) {
      const size_t idx = h.vertex_offset + i;
      g.Ci[idx] = shade_grid_vertex<T>(m, vars, displaced, lights, light_count, g.P[idx], g.N[idx],
                                       prim.u_range, prim.v_range, g.u[idx], g.v[idx],
                                       g.leaf_hash[k], uint32_t(i));
    }
    progress.advance();
  });
}

#define REYES_INSTANTIATE_DICE(T, K)                                                         \
  template GridSet<T> dice_grids<T, K>(const Scene&, const SplitResult<T, K>&, RenderStats&, \
                                       StageProgress&);
REYES_INSTANTIATE_DICE(float, 1)
REYES_INSTANTIATE_DICE(float, 2)
REYES_INSTANTIATE_DICE(float, 4)
REYES_INSTANTIATE_DICE(double, 1)
REYES_INSTANTIATE_DICE(double, 2)
REYES_INSTANTIATE_DICE(double, 4)
#undef REYES_INSTANTIATE_DICE
template void cull_backfacing_grids<float>(const CameraT<float>&, GridSet<float>&,
                                           std::vector<LeafRecord>&, RenderStats&);
template void cull_backfacing_grids<double>(const CameraT<double>&, GridSet<double>&,
                                            std::vector<LeafRecord>&, RenderStats&);
template void shade_grids<float>(const Scene&, GridSet<float>&, StageProgress&);
template void shade_grids<double>(const Scene&, GridSet<double>&, StageProgress&);

}  // namespace reyes::detail
