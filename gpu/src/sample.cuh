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

// The sample stage's counters for one warp's grid (every lane adds its own).
__device__ __forceinline__ void count_sampling(const DeviceFrame& f, unsigned tested, unsigned hits,
                                               unsigned outside) {
  warp_count(f, kSamplesTested, tested);
  warp_count(f, kSamplesHit, hits);
  warp_count(f, kOutsideGuardBand, outside);
}

// The placement loop below holds fixed-point corners in 32 bits.
static_assert(kGuardBandPixels * kSubpixel + 1 < 2147483647.0, "fixed point must fit 32 bits");

// Pass 1 of a moving frame under the coherent or repetitive strategy, balanced over the warp.
// The shared rasterize_moving_micropolygon gives each lane a micropolygon and tests its
// placements' pixels one lane at a time; a placement touches 1 to 9 pixels, so most lanes of a
// warp idled (7.6 of 32 active on the mbdof teapot, ncu). Here the lanes place their
// micropolygons for one (cell, s) at a time, as that loop does, and then share out the
// placements' (pixel) tests evenly: the same tests (the same cell_pixels), each by the shared
// cover_sample, so the same keys and counts. Every lane calls it.
template <int K>
__device__ inline void sample_moving_grid_placed(const DeviceFrame& f, const GridRecord& g) {
  unsigned tested = 0, outside = 0, hits = 0;
  const RasterTarget& target = f.params.target;
  const unsigned mps = grid_micropolygon_count(g.nu, g.nv);
  const bool sides_one = (g.flags & kGridSidesOne) != 0;
  const bool flip = (g.flags & kGridFlipNormal) != 0;
  const int spp = target.sampler.spp(), k = pattern_cell_size(target.sampler);
  const int lane = lane_id();
  // Sample s's stratum box, held by lane s when every box fits the warp: one shuffle per
  // placement instead of dividing by the strata counts (a repetitive frame places each
  // micropolygon k x k x spp times).
  const bool boxes_in_lanes = spp <= 32;
  const uint32_t lane_box =
      boxes_in_lanes && lane < spp ? pack_stratum_box(stratum_box(target.sampler, lane)) : 0u;
  for (unsigned m0 = 0; m0 < mps; m0 += 32) {
    const unsigned m = m0 + unsigned(lane);
    Vec3<float> P[4][K];
    float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool live = m < mps;
    if (live) {
      uint32_t idx[4];
      micropolygon_key_corners<K>(f, g, m, P, idx);
      live = moving_region<K>(f.params.camera, P, x0, y0, x1, y1);
      if (!live) ++outside;
      // Nothing to place in a window the region misses.
      live = live && region_meets_window(target, y0, y1);
    }
    const int64_t rx0 = int64_t(floorf(x0)), rx1 = int64_t(floorf(x1));
    const int64_t ry0 = int64_t(floorf(y0)), ry1 = int64_t(floorf(y1));
    const uint32_t id = micropolygon_id(g.leaf_hash, m);
    for (int cy = 0; cy < k; ++cy)
      for (int cx = 0; cx < k; ++cx) {
        const bool reached = live && cell_reached(cx, rx0, rx1, k) && cell_reached(cy, ry0, ry1, k);
        for (int s = 0; s < spp; ++s) {
          // This lane's placement and how many pixels it tests, held in 32 bits (a valid
          // corner lies inside the guard band, 2^20 pixels of 2^8 units; a pixel inside the
          // window): the placement stays in registers through the tests below.
          int32_t qx[4] = {}, qy[4] = {};
          float qz[4] = {};
          int32_t px0 = 0, py0 = 0, columns = 1;
          unsigned n = 0;
          const uint32_t packed_box = boxes_in_lanes
                                          ? __shfl_sync(~0u, lane_box, s)
                                          : pack_stratum_box(stratum_box(target.sampler, s));
          if (reached) {
            RasterVertex<float> c[4];
            moving_corners<K>(f.params.camera, f.params.motion, P,
                              sample_time_lens(target, cx, cy, s), c);
            if (c[0].valid && c[1].valid && c[2].valid && c[3].valid) {
              const CellPixels r =
                  cell_pixels(target, corner_bound(c), cx, cy, k, unpack_stratum_box(packed_box));
              n = unsigned(r.count());
              px0 = int32_t(r.px0), py0 = int32_t(r.py0), columns = int32_t(r.columns());
              for (int q = 0; q < 4; ++q)
                qx[q] = int32_t(c[q].p.x), qy[q] = int32_t(c[q].p.y), qz[q] = c[q].z;
            }
          }
          unsigned total = 0;
          const unsigned start = warp_exclusive_scan(n, total);
          const unsigned end = start + n;
          // The tests, 32 at a time: test t belongs to the first lane whose placement ends past it.
          for (unsigned t0 = 0; t0 < total; t0 += 32) {
            const unsigned t = t0 + unsigned(lane);
            const int owner = warp_owner(end, t);
            RasterVertex<float> oc[4];
            for (int q = 0; q < 4; ++q) {
              oc[q].p.x = __shfl_sync(~0u, qx[q], owner);
              oc[q].p.y = __shfl_sync(~0u, qy[q], owner);
              oc[q].z = __shfl_sync(~0u, qz[q], owner);
              oc[q].valid = true;
            }
            const unsigned local = t - __shfl_sync(~0u, start, owner);
            const int owner_columns = __shfl_sync(~0u, columns, owner);
            const int64_t opx0 = __shfl_sync(~0u, px0, owner), opy0 = __shfl_sync(~0u, py0, owner);
            const uint32_t owner_id = __shfl_sync(~0u, id, owner);
            if (t >= total) continue;
            const int64_t px = opx0 + int64_t(local % unsigned(owner_columns)) * k;
            const int64_t py = opy0 + int64_t(local / unsigned(owner_columns)) * k;
            const uint32_t i = window_sample_index(target, px, py, s);
            int32_t sx, sy;
            window_sample_position(target, i, px, py, s, sx, sy);
            ++tested;
            auto visit = [&](float z, const float*) {
              ++hits;
              atomicMin(f.keys + i, (unsigned long long)visibility_key(z, owner_id));
            };
            cover_sample(target, oc, sides_one, flip, sx, sy, visit);
          }
        }
      }
  }
  count_sampling(f, tested, hits, outside);
}

// Pass 1 of a moving frame under the random strategy, balanced over the warp. With a lane per
// micropolygon through rasterize_moving_micropolygon, each lane walked its own search region and
// the regions differ in size, and a lens rejects most samples before the placement, so a warp
// ran 7.8 of 32 lanes on average (ncu, H100, the mbdof teapot at 960x540 x 16). Here the lanes
// share out the tests of their 32 micropolygons' regions one shutter slice at a time (one sample
// index at a time when nothing slices the shutter), as the placement loop above shares out its
// placements' pixels; a test the lens reach does not reject is handed to a free lane and placed
// once every lane holds one. The same tests (the shared region_pixels, slice_sample,
// random_sample, outside_lens_reach, cover_random_sample), so the same keys and counts. Every
// lane calls it.
template <int K>
__device__ inline void sample_moving_grid_random(const DeviceFrame& f, const GridRecord& g) {
  const RasterTarget& target = f.params.target;
  const CameraT<float>& cam = f.params.camera;
  const MotionKeys& motion = f.params.motion;
  const unsigned mps = grid_micropolygon_count(g.nu, g.nv);
  const bool sides_one = (g.flags & kGridSidesOne) != 0;
  const bool flip = (g.flags & kGridFlipNormal) != 0;
  const int spp = target.sampler.spp();
  const bool sliced = motion.count > 1 && target.time_stratum_sample;
  const bool lens = cam.has_lens();
  const int lane = lane_id();
  unsigned tested = 0, outside = 0, hits = 0;
  const unsigned lanes_below = (1u << lane) - 1u;
  // The camera's part of an owner's reach (its raster scales); the owner's bound comes by shuffle.
  LensReach<float> no_reach{};
  no_reach.scale_x = raster_scale_x(cam), no_reach.scale_y = raster_scale_y(cam);
  // The sample this lane holds for placement, and its micropolygon.
  bool holding = false;
  RandomSample held{};
  unsigned held_m = 0;
  auto place_held = [&]() {
    if (!holding) return;
    Vec3<float> P[4][K];
    uint32_t idx[4];
    micropolygon_key_corners<K>(f, g, held_m, P, idx);
    const uint32_t id = micropolygon_id(g.leaf_hash, held_m);
    auto visit = [&](uint32_t sample, float z, const float*) {
      ++hits;
      atomicMin(f.keys + sample, (unsigned long long)visibility_key(z, id));
    };
    cover_random_sample<K>(target, cam, motion, P, held, sides_one, flip, visit);
    holding = false;
  };
  for (unsigned m0 = 0; m0 < mps; m0 += 32) {
    const unsigned m = m0 + unsigned(lane);
    float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    LensReach<float> reach{};
    bool live = m < mps;
    if (live) {
      Vec3<float> P[4][K];
      uint32_t idx[4];
      micropolygon_key_corners<K>(f, g, m, P, idx);
      live = moving_region<K>(cam, P, x0, y0, x1, y1);
      if (!live) ++outside;
      // Nothing to test in a window the region misses.
      live = live && region_meets_window(target, y0, y1);
      if (live && lens && !sliced)
        reach = lens_reach(cam, moving_slice_bound<K>(cam, motion, P, 0.0f, 1.0f));
    }
    if (!__any_sync(~0u, live)) continue;
    for (int j = 0; j < spp; ++j) {
      float rx0 = x0, ry0 = y0, rx1 = x1, ry1 = y1;
      LensReach<float> r = reach;
      if (live && sliced) {
        Vec3<float> P[4][K];
        uint32_t idx[4];
        micropolygon_key_corners<K>(f, g, m, P, idx);
        random_slice<K>(cam, motion, P, j, spp, lens, rx0, ry0, rx1, ry1, r);
      }
      const CellPixels pixels = region_pixels(target, rx0, ry0, rx1, ry1);
      const unsigned long long n = live ? (unsigned long long)pixels.count() : 0ull;
      const int32_t px0 = int32_t(pixels.px0), py0 = int32_t(pixels.py0);
      const int32_t columns = live && n > 0 ? int32_t(pixels.columns()) : 1;
      unsigned long long total = 0;
      const unsigned long long start = warp_exclusive_scan(n, total);
      const unsigned long long end = start + n;
      // The tests, 32 at a time: test t belongs to the first lane whose region ends past it.
      for (unsigned long long t0 = 0; t0 < total; t0 += 32) {
        const unsigned long long t = t0 + unsigned(lane);
        const int owner = warp_owner(end, t);
        const unsigned long long local = t - __shfl_sync(~0u, start, owner);
        const int32_t owner_columns = __shfl_sync(~0u, columns, owner);
        const int64_t opx0 = __shfl_sync(~0u, px0, owner), opy0 = __shfl_sync(~0u, py0, owner);
        const unsigned owner_m = __shfl_sync(~0u, m, owner);
        LensReach<float> oreach = no_reach;
        if (lens) {  // (uniform over the warp)
          oreach.x0 = __shfl_sync(~0u, r.x0, owner), oreach.y0 = __shfl_sync(~0u, r.y0, owner);
          oreach.x1 = __shfl_sync(~0u, r.x1, owner), oreach.y1 = __shfl_sync(~0u, r.y1, owner);
          oreach.k_near = __shfl_sync(~0u, r.k_near, owner);
          oreach.k_far = __shfl_sync(~0u, r.k_far, owner);
        }
        bool keep = false;
        RandomSample rs{};
        if (t < total) {
          const int64_t px = opx0 + int64_t(local % unsigned(owner_columns));
          const int64_t py = opy0 + int64_t(local / unsigned(owner_columns));
          rs = random_sample(target, px, py, sliced ? slice_sample(target, px, py, j) : j);
          ++tested;
          keep = !(lens && outside_lens_reach(oreach, rs.tl, rs.sx, rs.sy));
        }
        // Hand the kept tests to lanes that hold none; place first if they do not all fit.
        const unsigned kept = __ballot_sync(~0u, keep);
        if (kept == 0) continue;
        if (__popc(kept) > __popc(__ballot_sync(~0u, !holding))) place_held();
        const unsigned free_lanes = __ballot_sync(~0u, !holding);
        const int rank = __popc(free_lanes & lanes_below);
        const bool take = !holding && rank < __popc(kept);
        const int from = take ? int(__fns(kept, 0, rank + 1)) : lane;
        const unsigned index = __shfl_sync(~0u, rs.index, from);
        const int32_t sx = __shfl_sync(~0u, rs.sx, from), sy = __shfl_sync(~0u, rs.sy, from);
        const float time = __shfl_sync(~0u, rs.tl.time, from);
        const float lens_x = __shfl_sync(~0u, rs.tl.lens_x, from);
        const float lens_y = __shfl_sync(~0u, rs.tl.lens_y, from);
        const unsigned from_m = __shfl_sync(~0u, owner_m, from);
        if (take) {
          held = RandomSample{index, sx, sy, SampleTimeLens{time, lens_x, lens_y}};
          held_m = from_m;
          holding = true;
        }
        if (__all_sync(~0u, holding)) place_held();
      }
    }
  }
  place_held();
  count_sampling(f, tested, hits, outside);
}

// Pass 1 (visibility) of a static frame, a lane per micropolygon through the shared
// rasterizer. Every lane calls it.
__device__ inline void sample_static_grid(const DeviceFrame& f, const GridRecord& g) {
  const unsigned mps = grid_micropolygon_count(g.nu, g.nv);
  const bool sides_one = (g.flags & kGridSidesOne) != 0;
  const bool flip = (g.flags & kGridFlipNormal) != 0;
  unsigned tested = 0, outside = 0, hits = 0;
  for (unsigned m = unsigned(lane_id()); m < mps; m += 32) {
    const uint32_t id = micropolygon_id(g.leaf_hash, m);
    RasterVertex<float> c[4];
    uint32_t idx[4];
    micropolygon_corners(f, g, m, c, idx);
    if (!(c[0].valid && c[1].valid && c[2].valid && c[3].valid)) {
      ++outside;
      continue;
    }
    auto visit = [&](uint32_t sample, float z, const float*) {
      ++hits;
      atomicMin(f.keys + sample, (unsigned long long)visibility_key(z, id));
    };
    tested += rasterize_micropolygon(f.params.target, c, sides_one, flip, visit);
  }
  count_sampling(f, tested, hits, outside);
}

// Whether a frame's moving grids are sampled by placement (coherent, repetitive) rather than
// by their regions' tests (random).
__host__ __device__ inline bool samples_by_placement(const FrameParams& p) {
  return p.moving && p.target.sampler.time_lens != TimeLensStrategy::kRandom;
}

// Pass 1 (visibility): 64-bit atomic minimum of the (depth, id) key, the loop chosen per frame
// (the megakernel's one kernel holds all three; multipass launches the one it needs, so no
// loop's registers weigh on the others). Every lane calls it.
template <int K, bool Moving>
__device__ inline void sample_grid(const DeviceFrame& f, const GridRecord& g) {
  if constexpr (Moving) {
    if (samples_by_placement(f.params))
      sample_moving_grid_placed<K>(f, g);
    else
      sample_moving_grid_random<K>(f, g);
  } else {
    sample_static_grid(f, g);
  }
}

}  // namespace reyes::gpu::detail
