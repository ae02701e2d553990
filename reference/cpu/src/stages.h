// The CPU pipeline's stage functions (internal to reference/cpu).
#pragma once

#include <vector>

#include "reyes/core/rasterize.h"
#include "reyes/core/records.h"
#include "reyes/core/split_decision.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/frame/progress.h"

namespace reyes::detail {

// A leaf that will be diced, with its control points.
template <typename T>
struct DicedLeaf {
  PatchItem<T> item;
  int nu, nv;
};

template <typename T>
struct SplitResult {
  std::vector<LeafRecord> leaves;   // canonical order
  std::vector<DicedLeaf<T>> diced;  // parallel to the leaves whose outcome is kDiced
  std::vector<uint32_t> diced_leaf_index;
};

// Bound/Split over every primitive, in parallel; deterministic. Throws ResourceLimitExceeded
// when the frame needs more than `max_work_items` bound tests.
template <typename T>
SplitResult<T> bound_and_split(const Scene& scene, const SplitParams<T>& params,
                               uint64_t max_work_items, RenderStats& stats,
                               StageProgress& progress);

// Grids with P, N (camera space), u, v, then shading; fills StageData-shaped arrays.
template <typename T>
struct GridSet {
  std::vector<GridHeader> headers;
  std::vector<Vec3<T>> P, N;
  std::vector<float> u, v;
  std::vector<Vec3<T>> Ci;
  std::vector<uint32_t> leaf_hash;  // per grid
};

template <typename T>
GridSet<T> dice_grids(const Scene& scene, const SplitResult<T>& split, StageProgress& progress);
template <typename T>
void shade_grids(const Scene& scene, GridSet<T>& grids, StageProgress& progress);

// Backface outcome for Sides 1 grids whose micropolygons all face away; marks the leaves.
template <typename T>
void cull_backfacing_grids(const CameraT<T>& camera, GridSet<T>& grids,
                           std::vector<LeafRecord>& leaves, RenderStats& stats);

struct SampleBuffers {
  std::vector<uint64_t> keys;                    // visibility keys
  std::vector<float> color;                      // 3 per sample
  std::vector<uint32_t> winner_grid, winner_mp;  // when keeping stage data
};

template <typename T>
void sample_grids(const RasterTarget& target, const CameraT<T>& camera, const GridSet<T>& grids,
                  bool keep_winners, SampleBuffers& buffers, RenderStats& stats,
                  StageProgress& progress);  // counts 2 per grid (visibility, colour)

}  // namespace reyes::detail
