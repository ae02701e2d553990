// Sample on the device (pass 1, visibility): one warp per grid, lanes over micropolygons, for
// both schedules. Coverage, depth and the key are the shared rasterizers' (rasterize_micropolygon
// for static frames, rasterize_moving_micropolygon when each sample has its own time and lens
// position; micropolygon_id, visibility_key); the GPU's own is the 64-bit atomicMin on the key
// and the counters.
#pragma once

#include "device_frame.cuh"
#include "reyes/core/dice.h"
#include "reyes/core/grid.h"
#include "reyes/core/rasterize_moving.h"

namespace reyes::gpu::detail {

__device__ __forceinline__ Vec3<float> load_position(const float* a, size_t o) {
  return Vec3<float>(__ldcg(a + o * 3), __ldcg(a + o * 3 + 1), __ldcg(a + o * 3 + 2));
}

// Corners of micropolygon m of grid g in raster space and their vertex indices in the grid.
__device__ __forceinline__ void micropolygon_corners(const DeviceFrame& f, const GridRecord& g,
                                                     unsigned m, RasterVertex<float> c[4],
                                                     uint32_t idx[4]) {
  micropolygon_corner_indices(g.nu, m, idx);
  for (int q = 0; q < 4; ++q)
    c[q] = make_raster_vertex(f.params.camera, load_position(f.P, g.vertex_offset + idx[q]));
}

// Camera-space corners of micropolygon m of grid g at each of the K motion keys.
template <int K>
__device__ __forceinline__ void micropolygon_key_corners(const DeviceFrame& f, const GridRecord& g,
                                                         unsigned m, Vec3<float> (&P)[4][K],
                                                         uint32_t idx[4]) {
  micropolygon_corner_indices(g.nu, m, idx);
  for (int q = 0; q < 4; ++q) {
    const size_t o = g.vertex_offset + idx[q];
    P[q][0] = load_position(f.P, o);
    for (int k = 1; k < K; ++k)
      P[q][k] = load_position(f.P_later, size_t(k - 1) * f.cap.vertices + o);
  }
}

// Pass 1 (visibility): 64-bit atomic minimum of the (depth, id) key. Every lane calls it.
template <int K, bool Moving>
__device__ inline void sample_grid(const DeviceFrame& f, const GridRecord& g) {
  const unsigned mps = grid_micropolygon_count(g.nu, g.nv);
  const bool sides_one = (g.flags & kGridSidesOne) != 0;
  const bool flip = (g.flags & kGridFlipNormal) != 0;
  unsigned tested = 0, outside = 0, hits = 0;
  for (unsigned m = unsigned(lane_id()); m < mps; m += 32) {
    const uint32_t id = micropolygon_id(g.leaf_hash, m);
    unsigned long long* keys = f.keys;
    if constexpr (Moving) {
      Vec3<float> P[4][K];
      uint32_t idx[4];
      micropolygon_key_corners<K>(f, g, m, P, idx);
      float x0, y0, x1, y1;
      if (!moving_region<K>(f.params.camera, P, x0, y0, x1, y1)) {
        ++outside;
        continue;
      }
      auto visit = [&](uint32_t sample, float z, const float*) {
        ++hits;
        atomicMin(keys + sample, (unsigned long long)visibility_key(z, id));
      };
      tested += rasterize_moving_micropolygon<K>(f.params.target, f.params.camera, f.params.motion,
                                                 P, sides_one, flip, visit);
    } else {
      RasterVertex<float> c[4];
      uint32_t idx[4];
      micropolygon_corners(f, g, m, c, idx);
      if (!(c[0].valid && c[1].valid && c[2].valid && c[3].valid)) {
        ++outside;
        continue;
      }
      auto visit = [&](uint32_t sample, float z, const float*) {
        ++hits;
        atomicMin(keys + sample, (unsigned long long)visibility_key(z, id));
      };
      tested += rasterize_micropolygon(f.params.target, c, sides_one, flip, visit);
    }
  }
  warp_count(f, kSamplesTested, tested);
  warp_count(f, kSamplesHit, hits);
  warp_count(f, kOutsideGuardBand, outside);
}

}  // namespace reyes::gpu::detail
