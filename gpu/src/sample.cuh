// Sample on the device (pass 1, visibility): one warp per grid, lanes over micropolygons, for
// both schedules. Coverage, depth and the key are the shared rasterizer's
// (rasterize_micropolygon, micropolygon_id, visibility_key); the GPU's own is the 64-bit
// atomicMin on the key and the counters.
#pragma once

#include "device_frame.cuh"
#include "reyes/core/dice.h"
#include "reyes/core/grid.h"

namespace reyes::gpu::detail {

// Corners of micropolygon m of grid g in raster space and their vertex indices in the grid.
__device__ __forceinline__ void micropolygon_corners(const DeviceFrame& f, const GridRecord& g,
                                                     unsigned m, RasterVertex<float> c[4],
                                                     uint32_t idx[4]) {
  micropolygon_corner_indices(g.nu, m, idx);
  for (int q = 0; q < 4; ++q) {
    const unsigned o = g.vertex_offset + idx[q];
    c[q] = make_raster_vertex(
        f.params.camera,
        Vec3<float>(__ldcg(f.P + o * 3), __ldcg(f.P + o * 3 + 1), __ldcg(f.P + o * 3 + 2)));
  }
}

// Pass 1 (visibility): 64-bit atomic minimum of the (depth, id) key. Every lane calls it.
__device__ inline void sample_grid(const DeviceFrame& f, const GridRecord& g) {
  const unsigned mps = grid_micropolygon_count(g.nu, g.nv);
  const bool sides_one = (g.flags & kGridSidesOne) != 0;
  const bool flip = (g.flags & kGridFlipNormal) != 0;
  unsigned tested = 0, outside = 0;
  for (unsigned m = unsigned(lane_id()); m < mps; m += 32) {
    RasterVertex<float> c[4];
    uint32_t idx[4];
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

}  // namespace reyes::gpu::detail
