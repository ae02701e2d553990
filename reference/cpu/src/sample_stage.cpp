// Sample: visibility by the minimum packed (depth, id) key over every micropolygon, then a
// second pass that writes colours where a micropolygon holds the winning key. Both passes are
// order-independent, so the result is the same for any thread count.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <atomic>

#include "reyes/core/dice.h"
#include "reyes/core/grid.h"
#include "reyes/core/rasterize_moving.h"
#include "stages.h"

namespace reyes::detail {

namespace {

void atomic_min_u64(uint64_t* target, uint64_t value) {
  uint64_t current = __atomic_load_n(target, __ATOMIC_RELAXED);
  while (value < current && !__atomic_compare_exchange_n(target, &current, value, true,
                                                         __ATOMIC_RELAXED, __ATOMIC_RELAXED)) {
  }
}

// Which micropolygon ids hold some sample's key after pass 1, as bits indexed by the id scaled
// to the set's size (ids are hashes): pass 2 re-rasterizes only the micropolygons that may, so
// one hidden everywhere, or moving over samples another one wins, is rasterized once. A false
// positive only costs a rasterization; the colour pass still matches every key exactly.
class WinnerIds {
 public:
  // Half a byte per sample: at most one bit in four set, so at most a quarter of the losers
  // pass (resource_limits.cpp counts it).
  static constexpr uint64_t kBitsPerSample = 4;

  explicit WinnerIds(const std::vector<uint64_t>& keys) {
    const uint64_t wanted = (uint64_t(keys.size()) * kBitsPerSample + 63) / 64 * 64;
    bits_ = wanted < 64 ? 64 : wanted > (uint64_t(1) << 32) ? uint64_t(1) << 32 : wanted;
    words_.assign(size_t(bits_ / 64), 0);
    for (uint64_t key : keys)
      if (key != kEmptyKey) {
        const uint64_t b = bit(uint32_t(key));
        words_[size_t(b >> 6)] |= uint64_t(1) << (b & 63);
      }
  }
  bool may_hold(uint32_t id) const {
    const uint64_t b = bit(id);
    return (words_[size_t(b >> 6)] >> (b & 63)) & 1u;
  }

 private:
  uint64_t bit(uint32_t id) const { return (uint64_t(id) * bits_) >> 32; }
  std::vector<uint64_t> words_;
  uint64_t bits_ = 64;
};

// Calls fn(grid_index, mp_index, corners, sides_one, flip) for every micropolygon of grid k.
template <typename T, typename Fn>
void for_each_micropolygon(const CameraT<T>& camera, const GridSet<T>& grids, size_t k,
                           std::vector<RasterVertex<T>>& scratch, Fn&& fn) {
  const GridHeader& h = grids.headers[k];
  const size_t count = grid_vertex_count(h.nu, h.nv);
  scratch.resize(count);
  for (size_t i = 0; i < count; ++i)
    scratch[i] = make_raster_vertex(camera, grids.P[h.vertex_offset + i]);
  const bool sides_one = (h.flags & kGridSidesOne) != 0;
  const bool flip = (h.flags & kGridFlipNormal) != 0;
  for (int j = 0; j < h.nv; ++j) {
    for (int i = 0; i < h.nu; ++i) {
      uint32_t corner_index[4];
      micropolygon_corner_indices(h.nu, i, j, corner_index);
      RasterVertex<T> c[4];
      for (int q = 0; q < 4; ++q) c[q] = scratch[corner_index[q]];
      fn(uint32_t(j * h.nu + i), c, corner_index, sides_one, flip);
    }
  }
}

// How a grid's micropolygons cover samples: calls fn(mp, corner_index, raster) per micropolygon,
// where raster(visit) samples it, calling visit(sample, depth, weights[4]) per covered sample and
// returning the samples tested; counts in `outside` those with a corner outside the guard band.
// Static: the precomputed raster corners, rasterize_micropolygon.
template <typename T>
struct StaticCoverage {
  const RasterTarget& target;
  const CameraT<T>& camera;
  const GridSet<T>& grids;
  template <typename Fn>
  void operator()(size_t k, std::vector<RasterVertex<T>>& scratch, uint64_t& outside,
                  Fn&& fn) const {
    for_each_micropolygon(
        camera, grids, k, scratch,
        [&](uint32_t mp, const RasterVertex<T>* c, const uint32_t* idx, bool sides_one, bool flip) {
          if (!(c[0].valid && c[1].valid && c[2].valid && c[3].valid)) {
            ++outside;
            return;
          }
          auto raster = [&](auto& visit) {
            return rasterize_micropolygon(target, c, sides_one, flip, visit);
          };
          fn(mp, idx, raster);
        });
  }
};

// Moving or defocused: each micropolygon's corners at every key, rasterize_moving_micropolygon.
template <typename T, int K>
struct MovingCoverage {
  const RasterTarget& target;
  const CameraT<T>& camera;
  const MotionKeys& motion;
  const GridSet<T>& grids;
  template <typename Fn>
  void operator()(size_t k, std::vector<RasterVertex<T>>&, uint64_t& outside, Fn&& fn) const {
    const GridHeader& h = grids.headers[k];
    const bool sides_one = (h.flags & kGridSidesOne) != 0;
    const bool flip = (h.flags & kGridFlipNormal) != 0;
    for (int j = 0; j < h.nv; ++j) {
      for (int i = 0; i < h.nu; ++i) {
        uint32_t idx[4];
        micropolygon_corner_indices(h.nu, i, j, idx);
        Vec3<T> P[4][K];
        grids.template key_corners<K>(h, idx, P);
        T x0, y0, x1, y1;
        if (!moving_region<K>(camera, P, x0, y0, x1, y1)) {
          ++outside;
          continue;
        }
        auto raster = [&](auto& visit) {
          return rasterize_moving_micropolygon<K>(target, camera, motion, P, sides_one, flip,
                                                  visit);
        };
        fn(uint32_t(j * h.nu + i), idx, raster);
      }
    }
  }
};

// Pass 1 (visibility: the minimum key per sample) and pass 2 (colours, and winners, from the
// micropolygon holding each sample's key), over any coverage.
// `grid_list`: the grids to sample (null: every grid), and whether to count micropolygons
// outside the guard band (a bucket row leaves that to the row binning, bucket_rows.cpp).
template <typename T, typename Coverage>
void sample_passes(const Coverage& cover, const GridSet<T>& grids,
                   const std::vector<uint32_t>* grid_list, bool count_outside, bool keep_winners,
                   SampleBuffers& buffers, RenderStats& stats, StageProgress* progress) {
  uint64_t* keys = buffers.keys.data();
  tbb::enumerable_thread_specific<std::vector<RasterVertex<T>>> scratch;
  tbb::enumerable_thread_specific<uint64_t> tested(0), hits(0), outside(0);
  const size_t n = grid_list ? grid_list->size() : grids.headers.size();
  auto grid_at = [&](size_t i) { return grid_list ? size_t((*grid_list)[i]) : i; };
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    const size_t k = grid_at(i);
    const uint32_t lh = grids.leaf_hash[k];
    uint64_t my_tested = 0, my_hits = 0;
    cover(k, scratch.local(), outside.local(), [&](uint32_t mp, const uint32_t*, auto& raster) {
      const uint32_t id = micropolygon_id(lh, mp);
      auto visit = [&](uint32_t sample, T z, const T*) {
        ++my_hits;
        atomic_min_u64(keys + sample, visibility_key(float(z), id));
      };
      my_tested += raster(visit);
    });
    tested.local() += my_tested;
    hits.local() += my_hits;
    if (progress) progress->advance();
  });
  const WinnerIds winners(buffers.keys);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    const size_t k = grid_at(i);
    const uint32_t lh = grids.leaf_hash[k];
    const size_t voff = grids.headers[k].vertex_offset;
    uint64_t ignored = 0;
    cover(k, scratch.local(), ignored,
          [&](uint32_t mp, const uint32_t* corner_index, auto& raster) {
            const uint32_t id = micropolygon_id(lh, mp);
            if (!winners.may_hold(id)) return;
            auto visit = [&](uint32_t sample, T z, const T* w) {
              if (keys[sample] != visibility_key(float(z), id)) return;
              const Vec3<T> color = resolve_sample_color(
                  corner_index, w, [&](uint32_t v) { return grids.Ci[voff + v]; });
              buffers.color[size_t(sample) * 3 + 0] = float(color.x);
              buffers.color[size_t(sample) * 3 + 1] = float(color.y);
              buffers.color[size_t(sample) * 3 + 2] = float(color.z);
              if (keep_winners) {
                buffers.winner_grid[sample] = uint32_t(k);
                buffers.winner_mp[sample] = mp;
              }
            };
            raster(visit);
          });
    if (progress) progress->advance();
  });
  for (uint64_t t : tested) stats.samples_tested += t;
  for (uint64_t h : hits) stats.samples_hit += h;
  if (count_outside)
    for (uint64_t o : outside) stats.micropolygons_outside_guard_band += o;
}

// Calls fn(coverage) with the frame's coverage: static, or moving at its key count.
template <typename T, typename Fn>
void with_coverage(const RasterTarget& target, const CameraT<T>& camera, const MotionKeys& motion,
                   bool moving, const GridSet<T>& grids, Fn&& fn) {
  if (!moving)
    fn(StaticCoverage<T>{target, camera, grids});
  else if (grids.keys == 1)
    fn(MovingCoverage<T, 1>{target, camera, motion, grids});
  else if (grids.keys == 2)
    fn(MovingCoverage<T, 2>{target, camera, motion, grids});
  else
    fn(MovingCoverage<T, 4>{target, camera, motion, grids});
}

}  // namespace

template <typename T>
void sample_grids(const RasterTarget& target, const CameraT<T>& camera, const MotionKeys& motion,
                  bool moving, const GridSet<T>& grids, bool keep_winners, SampleBuffers& buffers,
                  RenderStats& stats, StageProgress& progress) {
  const size_t sample_count =
      size_t(target.width) * size_t(target.height) * size_t(target.sampler.spp());
  buffers.keys.assign(sample_count, kEmptyKey);
  buffers.color.assign(sample_count * 3, 0.0f);
  if (keep_winners) {
    buffers.winner_grid.assign(sample_count, ~0u);
    buffers.winner_mp.assign(sample_count, ~0u);
  }
  with_coverage(target, camera, motion, moving, grids, [&](const auto& cover) {
    sample_passes(cover, grids, nullptr, true, keep_winners, buffers, stats, &progress);
  });
  stats.samples_total = sample_count;
  uint64_t covered = 0;
  for (uint64_t key : buffers.keys) covered += key != kEmptyKey;
  stats.samples_covered = covered;
}

template <typename T>
void sample_bucket_row(const RasterTarget& row_target, const CameraT<T>& camera,
                       const MotionKeys& motion, bool moving, const GridSet<T>& grids,
                       const std::vector<uint32_t>& grid_list, SampleBuffers& buffers,
                       RenderStats& stats) {
  with_coverage(row_target, camera, motion, moving, grids, [&](const auto& cover) {
    sample_passes(cover, grids, &grid_list, false, false, buffers, stats, nullptr);
  });
}

#define REYES_INSTANTIATE_SAMPLE_STAGE(T)                                                        \
  template void sample_bucket_row<T>(const RasterTarget&, const CameraT<T>&, const MotionKeys&,  \
                                     bool, const GridSet<T>&, const std::vector<uint32_t>&,      \
                                     SampleBuffers&, RenderStats&);                              \
  template void sample_grids<T>(const RasterTarget&, const CameraT<T>&, const MotionKeys&, bool, \
                                const GridSet<T>&, bool, SampleBuffers&, RenderStats&,           \
                                StageProgress&);
REYES_INSTANTIATE_SAMPLE_STAGE(float)
REYES_INSTANTIATE_SAMPLE_STAGE(double)

}  // namespace reyes::detail
