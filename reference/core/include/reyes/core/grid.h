// The layout of a diced grid, written once: (nu+1) x (nv+1) vertices row-major along u, and
// micropolygon mp = j * nu + i with corners 0 = (i, j), 1 = (i+1, j), 2 = (i+1, j+1),
// 3 = (i, j+1). The rasterizer, the backface cull, the colour resolve and the oracle all read
// corners through these.
#pragma once

#include <cstdint>

#include "reyes/core/hd.h"
#include "reyes/core/vec.h"

namespace reyes {

// Per-grid flags (GridHeader::flags, the GPU's grid records).
enum GridFlags : uint32_t {
  kGridSidesOne = 1u,    // Sides 1: back-facing micropolygons are culled
  kGridFlipNormal = 2u,  // the outward normal is -(dPdu x dPdv)
};
REYES_HDI uint32_t grid_flags(bool sides_one, bool flip_normal) {
  return (sides_one ? kGridSidesOne : 0u) | (flip_normal ? kGridFlipNormal : 0u);
}

REYES_HDI uint32_t grid_vertex_count(int nu, int nv) {
  return uint32_t(nu + 1) * uint32_t(nv + 1);
}
REYES_HDI uint32_t grid_micropolygon_count(int nu, int nv) {
  return uint32_t(nu) * uint32_t(nv);
}

// Vertex indices (within the grid) of the corners of micropolygon (i, j).
REYES_HDI void micropolygon_corner_indices(int nu, int i, int j, uint32_t idx[4]) {
  const uint32_t row = uint32_t(nu) + 1;
  const uint32_t base = uint32_t(j) * row + uint32_t(i);
  idx[0] = base;
  idx[1] = base + 1;
  idx[2] = base + row + 1;
  idx[3] = base + row;
}

REYES_HDI void micropolygon_corner_indices(int nu, uint32_t mp, uint32_t idx[4]) {
  micropolygon_corner_indices(nu, int(mp % uint32_t(nu)), int(mp / uint32_t(nu)), idx);
}

// The colour of a covered sample: the corners' colours weighted by the rasterizer's corner
// weights (they sum to one). `color_at(k)` is the shaded colour of grid vertex k.
template <typename T, typename ColorAt>
REYES_HDI Vec3<T> resolve_sample_color(const uint32_t idx[4], const T w[4], ColorAt&& color_at) {
  Vec3<T> color;
  for (int q = 0; q < 4; ++q) color += color_at(idx[q]) * w[q];
  return color;
}

}  // namespace reyes
