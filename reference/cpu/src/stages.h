// The CPU pipeline's stage functions (internal to reference/cpu). K is the frame's compiled
// motion key count (1: static); every stage is written once for any K.
#pragma once

#include <vector>

#include "huge_page_allocator.h"
#include "reyes/core/motion.h"
#include "reyes/core/rasterize.h"
#include "reyes/core/records.h"
#include "reyes/core/split_decision.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/frame/progress.h"

namespace reyes::detail {

// A leaf that will be diced, with its control points at every key.
template <typename T, int K>
struct DicedLeaf {
  PatchItem<T, K> item;
  int nu, nv;
};

template <typename T, int K>
struct SplitResult {
  std::vector<LeafRecord> leaves;      // canonical order
  std::vector<DicedLeaf<T, K>> diced;  // parallel to the leaves whose outcome is kDiced
  std::vector<uint32_t> diced_leaf_index;
  // Every primitive's control points at the K keys (prim-major): crack-free dicing evaluates
  // edge vertices from them.
  std::vector<BezierPatch<T>> roots;
  bool crack_free = false;
};

// Bound/Split over every primitive (at the frame's motion keys), in parallel; deterministic.
// Throws ResourceLimitExceeded when the frame needs more than `max_work_items` bound tests.
template <typename T, int K>
SplitResult<T, K> bound_and_split(const Scene& scene, const FrameMotion& motion,
                                  const SplitParams<T>& params, uint64_t max_work_items,
                                  RenderStats& stats, StageProgress& progress);

// Grids with P (every key), N (the first key), u, v (camera space), then shading.
template <typename T>
struct GridSet {
  int keys = 1;  // motion key slots K
  std::vector<GridHeader> headers;
  // (frame-sized: in huge pages, see huge_page_allocator.h)
  FrameArray<Vec3<T>> P, N;
  FrameArray<Vec3<T>> P_later;  // keys 1..K-1, key-major: (k - 1) * P.size() + vertex
  FrameArray<float> u, v;
  FrameArray<Vec3<T>> Ci;
  std::vector<uint32_t> leaf_hash;  // per grid
  const Vec3<T>& key_position(int key, size_t vertex) const {
    return key == 0 ? P[vertex] : P_later[size_t(key - 1) * P.size() + vertex];
  }
  // A micropolygon's corners (vertex indices idx[4] in grid h) at each of the K keys.
  template <int K>
  void key_corners(const GridHeader& h, const uint32_t idx[4], Vec3<T> (&out)[4][K]) const {
    for (int q = 0; q < 4; ++q)
      for (int key = 0; key < K; ++key) out[q][key] = key_position(key, h.vertex_offset + idx[q]);
  }
};

template <typename T, int K>
GridSet<T> dice_grids(const Scene& scene, const SplitResult<T, K>& split, RenderStats& stats,
                      StageProgress& progress);
template <typename T>
void shade_grids(const Scene& scene, GridSet<T>& grids, StageProgress& progress);

// Backface outcome for Sides 1 grids whose micropolygons all face away; marks the leaves. Not
// applied when sampling is 3D (a grid can turn towards the camera during the shutter or face a
// point of the lens).
template <typename T>
void cull_backfacing_grids(const CameraT<T>& camera, GridSet<T>& grids,
                           std::vector<LeafRecord>& leaves, RenderStats& stats);

struct SampleBuffers {
  std::vector<uint64_t> keys;                    // visibility keys
  std::vector<float> color;                      // 3 per sample
  std::vector<uint32_t> winner_grid, winner_mp;  // when keeping stage data
};

// Visibility then colour. With `moving` set, every sample sees the micropolygons at its own
// time and lens position (rasterize_moving.h); target.time_lens must be set.
template <typename T>
void sample_grids(const RasterTarget& target, const CameraT<T>& camera, const MotionKeys& motion,
                  bool moving, const GridSet<T>& grids, bool keep_winners, SampleBuffers& buffers,
                  RenderStats& stats, StageProgress& progress);  // counts 2 per grid

// One bucket row: `row_target` is a window of the frame (RasterTarget::row0/rows, its tables
// the window's), `grid_list` the grids that reach it. Fills buffers.keys and buffers.color for
// the row's samples, which the caller has sized and cleared (kEmptyKey, 0); adds the row's tests
// and hits to `stats` (each sample is tested in exactly one row, so the frame's totals are the
// whole-frame sampler's).
template <typename T>
void sample_bucket_row(const RasterTarget& row_target, const CameraT<T>& camera,
                       const MotionKeys& motion, bool moving, const GridSet<T>& grids,
                       const std::vector<uint32_t>& grid_list, SampleBuffers& buffers,
                       RenderStats& stats);

}  // namespace reyes::detail
