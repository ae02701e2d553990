// Sample and Filter bucket row by bucket row (Option "limits" "bucketsize": its height is the
// row's), so the sample buffers hold a few rows, not width x height x spp: each row's grids are
// sampled into the row's own buffers, the pixels whose filter support is complete are
// filtered, and rows no pixel still needs are dropped. A row is a window of the frame
// (RasterTarget::row0/rows): its samples keep their frame positions, times and lens positions,
// each is tested in exactly one row with the whole-frame sampler's key and colour, and the
// filter reads the same samples in the same order: the image is byte-identical.
#include "bucket_rows.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <type_traits>

#include "reyes/core/dice.h"
#include "reyes/core/grid.h"
#include "reyes/core/pixel_pipeline.h"
#include "reyes/core/rasterize_moving.h"
#include "reyes/core/records.h"

namespace reyes::detail {

namespace {

struct BucketRow {
  int y0 = 0, rows = 0;
  SampleBuffers buffers;
  std::vector<int32_t> xy;  // fixed point, frame positions
  // Moving frames under the random strategy: the row's time/lens entries and time strata.
  std::vector<float> time_lens;
  std::vector<uint16_t> time_strata;
};

// The rows kept, as filter_pixel and finish_pixel read samples (frame pixel coordinates): each
// pixel row's samples are its bucket row's block.
struct BucketRowSamples {
  const std::deque<BucketRow>& rows;
  int first_row_index, row_height, width, spp;
  SampleBlock block_of(int py) const {
    const BucketRow& r = rows[size_t(py / row_height - first_row_index)];
    return SampleBlock{
        r.buffers.keys.data(), r.buffers.color.data(), r.xy.data(), r.y0, width, spp};
  }
  void offset(int px, int py, int s, int& ox, int& oy, bool& is_covered) const {
    block_of(py).offset(px, py, s, ox, oy, is_covered);
  }
  bool coverage(int px, int py, int s, float& depth) const {
    return block_of(py).coverage(px, py, s, depth);
  }
  void color(int px, int py, int s, float rgb[3]) const { block_of(py).color(px, py, s, rgb); }
};

// The pixel rows [lo, hi] grid k can cover, and how many of its micropolygons are not sampled
// at all (a corner outside the guard band, at any key when moving): a static micropolygon's
// rows are its corners' (it is sampled only when all four are valid), a moving one's its
// region over the shutter and the lens (moving_region, the moving rasterizer's own bound).
// Returns false when the grid can cover no row.
template <typename T, int K>
bool grid_row_span(const CameraT<T>& camera, const GridSet<T>& grids, size_t k, bool moving,
                   std::vector<RasterVertex<T>>& scratch, int64_t& lo, int64_t& hi,
                   uint64_t& outside) {
  const GridHeader& h = grids.headers[k];
  lo = INT64_MAX, hi = INT64_MIN;
  if (!moving) {
    scratch.resize(grid_vertex_count(h.nu, h.nv));
    for (size_t i = 0; i < scratch.size(); ++i)
      scratch[i] = make_raster_vertex(camera, grids.P[h.vertex_offset + i]);
  }
  for (unsigned m = 0; m < grid_micropolygon_count(h.nu, h.nv); ++m) {
    uint32_t idx[4];
    micropolygon_corner_indices(h.nu, m, idx);
    if (!moving) {
      const RasterVertex<T>* c[4] = {&scratch[idx[0]], &scratch[idx[1]], &scratch[idx[2]],
                                     &scratch[idx[3]]};
      if (!(c[0]->valid && c[1]->valid && c[2]->valid && c[3]->valid)) {
        ++outside;
        continue;
      }
      for (const RasterVertex<T>* v : c) {
        const int64_t py = floor_div_subpixel(v->p.y);
        lo = py < lo ? py : lo;
        hi = py > hi ? py : hi;
      }
      continue;
    }
    Vec3<T> P[4][K];
    grids.template key_corners<K>(h, idx, P);
    T x0, y0, x1, y1;
    if (!moving_region<K>(camera, P, x0, y0, x1, y1)) {
      ++outside;
      continue;
    }
    lo = std::min(lo, int64_t(std::floor(y0)));
    hi = std::max(hi, int64_t(std::floor(y1)));
  }
  return lo <= hi;
}

// The bucket rows each grid reaches (grids wholly above or below the frame reach none); adds
// the micropolygons outside the guard band to `outside`.
template <typename T>
std::vector<std::vector<uint32_t>> grids_by_row(const CameraT<T>& camera, const GridSet<T>& grids,
                                                bool moving, int height, int row_height,
                                                int row_count, uint64_t& outside) {
  std::vector<int> first(grids.headers.size(), 0), last(grids.headers.size(), -1);
  tbb::enumerable_thread_specific<std::vector<RasterVertex<T>>> scratch;
  tbb::enumerable_thread_specific<uint64_t> skipped(0);
  tbb::parallel_for(size_t(0), grids.headers.size(), [&](size_t k) {
    int64_t lo, hi;
    auto span = [&](auto keys) {
      return grid_row_span<T, decltype(keys)::value>(camera, grids, k, moving, scratch.local(), lo,
                                                     hi, skipped.local());
    };
    const bool any = grids.keys == 1   ? span(std::integral_constant<int, 1>())
                     : grids.keys == 2 ? span(std::integral_constant<int, 2>())
                                       : span(std::integral_constant<int, 4>());
    if (!any || hi < 0 || lo >= height) return;
    first[k] = int(std::max<int64_t>(lo, 0) / row_height);
    last[k] = int(std::min<int64_t>(hi, height - 1) / row_height);
  });
  for (uint64_t n : skipped) outside += n;
  std::vector<std::vector<uint32_t>> rows;
  rows.resize(size_t(row_count));
  for (size_t k = 0; k < grids.headers.size(); ++k)
    for (int r = first[k]; r <= last[k]; ++r) rows[size_t(r)].push_back(uint32_t(k));
  return rows;
}

}  // namespace

template <typename T>
Image sample_and_filter_by_bucket_rows(const RasterTarget& frame_target, const CameraT<T>& camera,
                                       const MotionKeys& motion, bool moving,
                                       const GridSet<T>& grids, const RenderOptions& options,
                                       bool moments, int row_height, RenderStats& stats,
                                       double& filter_ms, StageProgress& progress) {
  RasterTarget target = frame_target;
  // The time/lens pattern of coherent and repetitive frames is a few cells, the frame's for
  // every row; the random strategy's is one entry per sample, made per row.
  const bool per_row_pattern = moving && target.sampler.time_lens == TimeLensStrategy::kRandom;
  std::vector<float> frame_time_lens;
  std::vector<uint16_t> frame_time_strata;
  if (moving && !per_row_pattern) {
    frame_time_lens = time_lens_table(target.width, target.height, target.sampler);
    frame_time_strata = time_stratum_table(target.width, target.height, target.sampler);
    target.time_lens = frame_time_lens.data();
    target.time_stratum_sample = frame_time_strata.data();
  }
  const int W = target.width, H = target.height, spp = target.sampler.spp();
  row_height = std::max(1, std::min(row_height, H));
  const int row_count = (H + row_height - 1) / row_height;
  const FilterTable table = filter_table_for(options.filter);
  const FilterTableView tv{table.weights.data(), table.tx, table.ty, table.rx, table.ry};
  const std::vector<std::vector<uint32_t>> by_row = grids_by_row(
      camera, grids, moving, H, row_height, row_count, stats.micropolygons_outside_guard_band);

  Image image(W, H, image_channel_names(moments));
  const size_t nc = size_t(image.channel_count());
  std::deque<BucketRow> kept;
  // Rows dropped, whose buffers the next rows reuse: a few rows' memory is allocated once, not
  // once per row (no page faults on fresh buffers, nothing for an allocator to hold back).
  std::vector<BucketRow> spare;
  int first_kept = 0, next_to_filter = 0;
  uint64_t covered = 0;
  for (int r = 0; r < row_count; ++r) {
    BucketRow row;
    if (!spare.empty()) {
      row = std::move(spare.back());
      spare.pop_back();
    }
    row.y0 = r * row_height;
    row.rows = std::min(row_height, H - row.y0);
    const size_t row_samples = size_t(W) * size_t(row.rows) * size_t(spp);
    row.xy.resize(row_samples * 2);
    row.buffers.keys.resize(row_samples);
    row.buffers.color.resize(row_samples * 3);
    // The positions, and the cleared buffers (each pixel row by the thread that samples it
    // first: no serial pass over the row's memory).
    tbb::parallel_for(0, row.rows, [&](int ly) {
      const size_t first = size_t(ly) * size_t(W) * size_t(spp), count = size_t(W) * size_t(spp);
      std::fill_n(row.buffers.keys.begin() + long(first), count, kEmptyKey);
      std::fill_n(row.buffers.color.begin() + long(first * 3), count * 3, 0.0f);
      for (int x = 0; x < W; ++x)
        for (int s = 0; s < spp; ++s) {
          const size_t i = ((size_t(ly) * size_t(W) + size_t(x)) * size_t(spp) + size_t(s)) * 2;
          sample_position(target.sampler, x, row.y0 + ly, s, row.xy[i], row.xy[i + 1]);
        }
    });
    RasterTarget row_target = target;
    row_target.row0 = row.y0;
    row_target.rows = row.rows;
    row_target.sample_xy = row.xy.data();
    if (per_row_pattern) {
      row.time_lens = time_lens_table(W, row.rows, target.sampler, row.y0);
      row.time_strata = time_stratum_table(W, row.rows, target.sampler, row.y0);
      row_target.time_lens = row.time_lens.data();
      row_target.time_stratum_sample = row.time_strata.data();
    }
    sample_bucket_row(row_target, camera, motion, moving, grids, by_row[size_t(r)], row.buffers,
                      stats);
    covered += tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, row_samples), uint64_t(0),
        [&](const tbb::blocked_range<size_t>& range, uint64_t n) {
          for (size_t i = range.begin(); i != range.end(); ++i)
            n += row.buffers.keys[i] != kEmptyKey;
          return n;
        },
        std::plus<uint64_t>());
    kept.push_back(std::move(row));

    // Pixels whose filter support lies in the rows sampled so far.
    const int sampled_to = std::min(H, (r + 1) * row_height);
    const int ready_to = sampled_to == H ? H : std::max(next_to_filter, sampled_to - tv.ry);
    const BucketRowSamples view{kept, first_kept, row_height, W, spp};
    const auto t_filter = std::chrono::steady_clock::now();
    tbb::parallel_for(next_to_filter, ready_to, [&](int y) {
      for (int x = 0; x < W; ++x) {
        const PixelSums sums = filter_pixel(tv, x, y, W, H, spp, view);
        finish_pixel(sums, x, y, spp, options.exposure_gain, options.exposure_gamma, moments, view,
                     &image.data[(size_t(y) * size_t(W) + size_t(x)) * nc]);
      }
    });
    filter_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_filter)
            .count();
    progress.advance();
    next_to_filter = ready_to;
    // Rows no unfiltered pixel reaches.
    while (!kept.empty() && kept.front().y0 + kept.front().rows <= next_to_filter - tv.ry) {
      spare.push_back(std::move(kept.front()));
      kept.pop_front();
      ++first_kept;
    }
  }
  stats.samples_total = uint64_t(W) * uint64_t(H) * uint64_t(spp);
  stats.samples_covered = covered;
  return image;
}

template Image sample_and_filter_by_bucket_rows<float>(const RasterTarget&, const CameraT<float>&,
                                                       const MotionKeys&, bool,
                                                       const GridSet<float>&, const RenderOptions&,
                                                       bool, int, RenderStats&, double&,
                                                       StageProgress&);
template Image sample_and_filter_by_bucket_rows<double>(const RasterTarget&, const CameraT<double>&,
                                                        const MotionKeys&, bool,
                                                        const GridSet<double>&,
                                                        const RenderOptions&, bool, int,
                                                        RenderStats&, double&, StageProgress&);

}  // namespace reyes::detail
