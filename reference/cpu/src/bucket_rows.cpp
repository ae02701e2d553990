// Sample and Filter of a static frame bucket row by bucket row (Option "limits" "bucketsize":
// its height is the row's), so the sample buffers hold a few rows, not width x height x spp:
// each row's grids are sampled into the row's own buffers, the pixels whose filter support
// is complete are filtered, and rows no pixel still needs are dropped. A sample is tested in
// exactly one row and its key and colour are the whole-frame sampler's (the same
// micropolygons, integer coverage unchanged by moving a row up a whole number of pixels), and
// the filter reads the same samples in the same order: the image is byte-identical.
#include "bucket_rows.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <deque>

#include "reyes/core/dice.h"
#include "reyes/core/grid.h"
#include "reyes/core/pixel_pipeline.h"
#include "reyes/core/records.h"

namespace reyes::detail {

namespace {

struct BucketRow {
  int y0 = 0, rows = 0;
  SampleBuffers buffers;
  std::vector<int32_t> xy;  // fixed point, y relative to the row's first pixel row
};

// The rows kept, as filter_pixel and finish_pixel read samples (global pixel coordinates).
struct BucketRowSamples {
  const std::deque<BucketRow>& rows;
  int first_row_index, row_height, width, spp;
  const BucketRow& row_of(int py) const { return rows[size_t(py / row_height - first_row_index)]; }
  size_t index(const BucketRow& r, int px, int py, int s) const {
    return (size_t(py - r.y0) * size_t(width) + size_t(px)) * size_t(spp) + size_t(s);
  }
  void offset(int px, int py, int s, int& ox, int& oy, bool& is_covered) const {
    const BucketRow& r = row_of(py);
    const size_t si = index(r, px, py, s);
    ox = r.xy[si * 2] - px * kSubpixel;
    oy = r.xy[si * 2 + 1] - (py - r.y0) * kSubpixel;
    is_covered = r.buffers.keys[si] != kEmptyKey;
  }
  bool coverage(int px, int py, int s, float& depth) const {
    const BucketRow& r = row_of(py);
    const uint64_t key = r.buffers.keys[index(r, px, py, s)];
    if (key == kEmptyKey) return false;
    depth = key_depth(key);
    return true;
  }
  void color(int px, int py, int s, float rgb[3]) const {
    const BucketRow& r = row_of(py);
    const float* c = &r.buffers.color[index(r, px, py, s) * 3];
    rgb[0] = c[0], rgb[1] = c[1], rgb[2] = c[2];
  }
};

// The bucket rows each grid's vertices reach (grids wholly above or below the frame reach
// none; a grid with no vertex in the guard band is counted by count_outside_guard_band only).
template <typename T>
std::vector<std::vector<uint32_t>> grids_by_row(const CameraT<T>& camera, const GridSet<T>& grids,
                                                int height, int row_height, int row_count) {
  std::vector<int> first(grids.headers.size(), 0), last(grids.headers.size(), -1);
  tbb::parallel_for(size_t(0), grids.headers.size(), [&](size_t k) {
    const GridHeader& h = grids.headers[k];
    int64_t lo = INT64_MAX, hi = INT64_MIN;
    for (size_t i = 0; i < grid_vertex_count(h.nu, h.nv); ++i) {
      const RasterVertex<T> v = make_raster_vertex(camera, grids.P[h.vertex_offset + i]);
      if (!v.valid) continue;
      const int64_t py = floor_div_subpixel(v.p.y);
      lo = py < lo ? py : lo;
      hi = py > hi ? py : hi;
    }
    if (lo > hi || hi < 0 || lo >= height) return;
    first[k] = int(std::max<int64_t>(lo, 0) / row_height);
    last[k] = int(std::min<int64_t>(hi, height - 1) / row_height);
  });
  std::vector<std::vector<uint32_t>> rows;
  rows.resize(size_t(row_count));
  for (size_t k = 0; k < grids.headers.size(); ++k)
    for (int r = first[k]; r <= last[k]; ++r) rows[size_t(r)].push_back(uint32_t(k));
  return rows;
}

}  // namespace

template <typename T>
Image sample_and_filter_by_bucket_rows(const RasterTarget& target, const CameraT<T>& camera,
                                       const GridSet<T>& grids, const RenderOptions& options,
                                       bool moments, int row_height, RenderStats& stats,
                                       double& filter_ms, StageProgress& progress) {
  const int W = target.width, H = target.height, spp = target.sampler.spp();
  row_height = std::max(1, std::min(row_height, H));
  const int row_count = (H + row_height - 1) / row_height;
  const FilterTable table = filter_table_for(options.filter);
  const FilterTableView tv{table.weights.data(), table.tx, table.ty, table.rx, table.ry};
  const std::vector<std::vector<uint32_t>> by_row =
      grids_by_row(camera, grids, H, row_height, row_count);
  stats.micropolygons_outside_guard_band += count_outside_guard_band(camera, grids);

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
    row.xy.resize(size_t(W) * size_t(row.rows) * size_t(spp) * 2);
    tbb::parallel_for(0, row.rows, [&](int ly) {
      for (int x = 0; x < W; ++x)
        for (int s = 0; s < spp; ++s) {
          const size_t i = ((size_t(ly) * size_t(W) + size_t(x)) * size_t(spp) + size_t(s)) * 2;
          sample_position(target.sampler, x, row.y0 + ly, s, row.xy[i], row.xy[i + 1]);
          row.xy[i + 1] -= row.y0 * kSubpixel;
        }
    });
    RasterTarget row_target = target;
    row_target.height = row.rows;
    row_target.sample_xy = row.xy.data();
    sample_static_bucket_row(row_target, row.y0, camera, grids, by_row[size_t(r)], row.buffers,
                             stats);
    for (uint64_t key : row.buffers.keys) covered += key != kEmptyKey;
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
                                                       const GridSet<float>&, const RenderOptions&,
                                                       bool, int, RenderStats&, double&,
                                                       StageProgress&);
template Image sample_and_filter_by_bucket_rows<double>(const RasterTarget&, const CameraT<double>&,
                                                        const GridSet<double>&,
                                                        const RenderOptions&, bool, int,
                                                        RenderStats&, double&, StageProgress&);

}  // namespace reyes::detail
