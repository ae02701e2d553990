// Sampling one micropolygon into the sample buffer: both rasterizers of the paper, written
// once for the host and the device. The caller's visitor does the buffer update (an atomic
// minimum in the visibility pass, a colour write in the resolve pass).
#pragma once

#include <cstdint>

#include "reyes/core/fixed_point.h"
#include "reyes/core/sampler.h"
#include "reyes/core/vec.h"

namespace reyes {

enum class Rasterizer : int32_t {
  kBoundingBox = 0,  // precise: every sample in the bounding box, integer edge functions
  kNearest = 1,      // fast and approximate: the micropolygon fills the pixel its centre is in
};

struct RasterTarget {
  int width, height;
  SamplerParams sampler;
  float near_clip, far_clip;
  Rasterizer rasterizer;
  // Optional table of every sample's fixed-point (x, y), pixel-major, 2 per sample; when null
  // positions are recomputed from the hash (same values either way).
  const int32_t* sample_xy = nullptr;
  // Moving or defocused frames (rasterize_moving.h): every distinct (time, lens x, lens y) of
  // the sampler's strategy, 3 floats each at time_lens_index(); the lens position already on the
  // unit disk. Null for static frames.
  const float* time_lens = nullptr;
  // Moving frames: at entry time_lens_index(p, width, px, py, j), the sample of pixel
  // (px, py) whose time lies in stratum j (the inverse of the time permutation), so the moving
  // rasterizer can test each time slice's samples only.
  const uint16_t* time_stratum_sample = nullptr;
  // The rows of the frame the sample buffers hold: [row0, row0 + rows) (rows 0: all of
  // `height`). A bucket row or a GPU band is a window: its samples keep the frame's positions,
  // coverage and time/lens entries, only stored in fewer rows, so they are the frame's bit for
  // bit. sample_xy, and time_lens and time_stratum_sample under the random strategy (one entry
  // per sample), hold the window's samples only.
  int row0 = 0;
  int rows = 0;
};

// One past the last frame row the target's buffers hold.
REYES_HDI int window_end(const RasterTarget& t) {
  return t.rows > 0 ? t.row0 + t.rows : t.height;
}

REYES_HDI int window_rows(const RasterTarget& t) {
  return window_end(t) - t.row0;
}

// Where sample s of frame pixel (px, py), a pixel inside the window, lies in the window's buffers.
REYES_HDI uint32_t window_sample_index(const RasterTarget& t, int64_t px, int64_t py, int s) {
  return uint32_t(((py - t.row0) * t.width + px) * t.sampler.spp()) + uint32_t(s);
}

// The fixed-point position of the window's sample i, sample s of pixel (px, py): read from the
// target's position table when it has one, else hashed again (the same values).
REYES_HDI void window_sample_position(const RasterTarget& t, uint32_t i, int64_t px, int64_t py,
                                      int s, int32_t& sx, int32_t& sy) {
  if (t.sample_xy) {
    sx = t.sample_xy[size_t(i) * 2];
    sy = t.sample_xy[size_t(i) * 2 + 1];
  } else {
    sample_position(t.sampler, int(px), int(py), s, sx, sy);
  }
}

// Where sample s of pixel (px, py) of a `width`-wide image finds its time and lens position in
// RasterTarget::time_lens: the strategy decides how many distinct ones there are (spp coherent,
// k*k*spp repetitive, one per sample random), and time_lens_count how many to tabulate.
REYES_HDI uint32_t time_lens_index(const SamplerParams& p, int width, int px, int py, int s) {
  const uint32_t spp = uint32_t(p.spp());
  if (p.time_lens == TimeLensStrategy::kCoherent) return uint32_t(s);
  if (p.time_lens == TimeLensStrategy::kRepetitive) {
    const uint32_t k = uint32_t(p.repeat_tile > 0 ? p.repeat_tile : 1);
    return ((uint32_t(py) % k) * k + uint32_t(px) % k) * spp + uint32_t(s);
  }
  return (uint32_t(py) * uint32_t(width) + uint32_t(px)) * spp + uint32_t(s);
}

REYES_HDI uint64_t time_lens_count(const SamplerParams& p, int width, int height) {
  const uint64_t spp = uint64_t(p.spp());
  if (p.time_lens == TimeLensStrategy::kCoherent) return spp;
  if (p.time_lens == TimeLensStrategy::kRepetitive) {
    const uint64_t k = uint64_t(p.repeat_tile > 0 ? p.repeat_tile : 1);
    return k * k * spp;
  }
  return uint64_t(width) * uint64_t(height) * spp;
}

// The pixel whose pattern entry `index` is (for tabulating: any pixel with that entry), in a
// table of a window whose first frame row is row0 (the random strategy tabulates the window's
// samples only).
REYES_HDI void time_lens_pixel(const SamplerParams& p, int width, uint64_t index, int& px, int& py,
                               int& s, int row0 = 0) {
  const uint64_t spp = uint64_t(p.spp());
  s = int(index % spp);
  const uint64_t cell = index / spp;
  if (p.time_lens == TimeLensStrategy::kCoherent) {
    px = py = 0;
  } else if (p.time_lens == TimeLensStrategy::kRepetitive) {
    const uint64_t k = uint64_t(p.repeat_tile > 0 ? p.repeat_tile : 1);
    px = int(cell % k);
    py = int(cell / k);
  } else {
    px = int(cell % uint64_t(width));
    py = int(cell / uint64_t(width)) + row0;
  }
}

// Entries in the target's time/lens tables (its window's, under the random strategy).
REYES_HDI uint64_t window_time_lens_count(const RasterTarget& t) {
  return time_lens_count(t.sampler, t.width, window_rows(t));
}

// time_lens_index in the target's tables (its window's, under the random strategy).
REYES_HDI uint32_t window_time_lens_index(const RasterTarget& t, int px, int py, int s) {
  const int wy = t.sampler.time_lens == TimeLensStrategy::kRandom ? py - t.row0 : py;
  return time_lens_index(t.sampler, t.width, px, wy, s);
}

// A grid vertex projected to the raster: fixed-point position and camera depth.
template <typename T>
struct RasterVertex {
  FixedPoint2 p;
  T z;
  bool valid;  // inside the guard band
};

// corner[q] by selection, not by address: an index known only at run time (the winding's flip)
// would put a device caller's corners in local memory.
template <typename T>
REYES_HDI RasterVertex<T> corner_at(const RasterVertex<T> corner[4], int q) {
  return q == 0 ? corner[0] : q == 1 ? corner[1] : q == 2 ? corner[2] : corner[3];
}

// floor(v / d) for d > 0 (C++ division truncates toward zero: wrong left of and above the
// screen's origin).
REYES_HDI int64_t floor_div(int64_t v, int64_t d) {
  return v >= 0 ? v / d : -((-v + d - 1) / d);
}
REYES_HDI int64_t floor_div_subpixel(int64_t v) {
  return floor_div(v, kSubpixel);
}

// The corners (0..3) of triangle `tri` (0: 0-1-2, 1: 0-2-3) of a micropolygon, in the winding
// the rasterizer sets it up with.
REYES_HDI void triangle_corners(int tri, bool flip, int idx[3]) {
  idx[0] = 0;
  idx[1] = tri == 0 ? 1 : 2;
  idx[2] = tri == 0 ? 2 : 3;
  if (flip) {
    int tmp = idx[1];
    idx[1] = idx[2];
    idx[2] = tmp;
  }
}

// Weights over the micropolygon's four corners of a covered sample (e[] from triangle_covers).
template <typename T>
REYES_HDI void corner_weights(const EdgeTriangle& t, const int64_t e[3], const int idx[3], T w[4]) {
  const T inv_area = T(1) / T(t.area);
  const T v[3] = {T(e[0]) * inv_area, T(e[1]) * inv_area, T(e[2]) * inv_area};
  const int q0 = pick_of_three(idx, t.order[0]), q1 = pick_of_three(idx, t.order[1]),
            q2 = pick_of_three(idx, t.order[2]);
  // (selected, not stored through the index, to stay in registers on the device)
  for (int q = 0; q < 4; ++q) w[q] = q == q0 ? v[0] : q == q1 ? v[1] : q == q2 ? v[2] : T(0);
}

// The nearest-neighbour rasterizer's footprint: the pixel the micropolygon's centre falls in
// and its mean depth; false when culled (Sides 1 facing away) or outside the depth range.
template <typename T>
REYES_HDI bool nearest_footprint(const RasterTarget& target, const RasterVertex<T> corner[4],
                                 bool cull_backfacing, bool flip, int64_t& px, int64_t& py, T& z) {
  // The centre is the corners' sum / 4, in subpixel units; one floor division of the sum keeps
  // a centre just left of (or above) a pixel boundary in the pixel it lies in.
  px = floor_div(corner[0].p.x + corner[1].p.x + corner[2].p.x + corner[3].p.x, 4 * kSubpixel);
  py = floor_div(corner[0].p.y + corner[1].p.y + corner[2].p.y + corner[3].p.y, 4 * kSubpixel);
  if (cull_backfacing) {
    int64_t area = edge_function(corner[0].p, corner[1].p, corner[2].p.x, corner[2].p.y) +
                   edge_function(corner[0].p, corner[2].p, corner[3].p.x, corner[3].p.y);
    if ((area > 0) == flip) return false;
  }
  z = (corner[0].z + corner[1].z + corner[2].z + corner[3].z) * T(0.25);
  return !(z < T(target.near_clip) || z > T(target.far_clip));
}

// Triangle `tri` of a micropolygon set up for coverage tests (live: not degenerate nor culled),
// with its corners' indices in the micropolygon and their depths.
template <typename T>
struct RasterTriangle {
  EdgeTriangle t;
  int idx[3];
  T z3[3];
  bool live;
};

template <typename T>
REYES_HDI RasterTriangle<T> raster_triangle(const RasterVertex<T> corner[4], int tri,
                                            bool cull_backfacing, bool flip) {
  RasterTriangle<T> r;
  triangle_corners(tri, flip, r.idx);
  const RasterVertex<T> a = corner_at(corner, r.idx[0]), b = corner_at(corner, r.idx[1]),
                        c = corner_at(corner, r.idx[2]);
  r.live = setup_triangle(a.p, b.p, c.p, cull_backfacing, r.t);
  r.z3[0] = a.z, r.z3[1] = b.z, r.z3[2] = c.z;
  return r;
}

// Coverage of the sample at (sx, sy) by one set-up triangle: visit(depth, weights[4]) when it
// covers it inside the depth range.
template <typename T, typename Visitor>
REYES_HDI void cover_with_triangle(const RasterTarget& target, const RasterTriangle<T>& r,
                                   int32_t sx, int32_t sy, Visitor& visit) {
  const EdgeTriangle& t = r.t;
  if (!r.live || sx < t.min_x || sx > t.max_x || sy < t.min_y || sy > t.max_y) return;
  int64_t e[3];
  if (!triangle_covers(t, sx, sy, e)) return;
  const T z = interpolate(t, e, r.z3);
  if (z < T(target.near_clip) || z > T(target.far_clip)) return;
  T w[4];
  corner_weights(t, e, r.idx, w);
  visit(z, w);
}

// Corners of micropolygon (i, j): 0 = (i, j), 1 = (i+1, j), 2 = (i+1, j+1), 3 = (i, j+1).
// Each sample of the strata the bound of its two triangles meets, in each pixel the bound
// touches, is tested once, against triangle 0 and then triangle 1 (a sample's calls keep that
// order, which rasterize_micropolygon_sample reproduces). The visitor is called as
// visit(sample_index, depth, weights[4]) for each covered sample, with weights over the four
// corners (they sum to one). `cull_backfacing`: Sides 1; `flip`: the primitive's outward normal is
// -(dPdu x dPdv). Returns the number of samples tested.
template <typename T, typename Visitor>
REYES_HD uint32_t rasterize_micropolygon(const RasterTarget& target,
                                         const RasterVertex<T> corner[4], bool cull_backfacing,
                                         bool flip, Visitor& visit) {
  const int spp = target.sampler.spp();
  const int64_t width = target.width, row0 = target.row0, row_end = window_end(target);
  if (!(corner[0].valid && corner[1].valid && corner[2].valid && corner[3].valid)) return 0;
  uint32_t tested = 0;
  if (target.rasterizer == Rasterizer::kNearest) {
    int64_t px, py;
    T z;
    if (!nearest_footprint(target, corner, cull_backfacing, flip, px, py, z)) return 0;
    if (px < 0 || py < row0 || px >= width || py >= row_end) return 0;
    const T w[4] = {T(0.25), T(0.25), T(0.25), T(0.25)};
    const uint32_t base = window_sample_index(target, px, py, 0);
    for (int s = 0; s < spp; ++s) visit(base + uint32_t(s), z, w);
    return uint32_t(spp);
  }
  const RasterTriangle<T> t0 = raster_triangle(corner, 0, cull_backfacing, flip);
  const RasterTriangle<T> t1 = raster_triangle(corner, 1, cull_backfacing, flip);
  if (!t0.live && !t1.live) return 0;
  // The bound of the live triangles: each sample in it is tested once, against both.
  const EdgeTriangle& first = t0.live ? t0.t : t1.t;
  const EdgeTriangle& second = t1.live ? t1.t : t0.t;
  const int64_t min_x = first.min_x < second.min_x ? first.min_x : second.min_x;
  const int64_t max_x = first.max_x > second.max_x ? first.max_x : second.max_x;
  const int64_t min_y = first.min_y < second.min_y ? first.min_y : second.min_y;
  const int64_t max_y = first.max_y > second.max_y ? first.max_y : second.max_y;
  int64_t px0 = floor_div_subpixel(min_x), px1 = floor_div_subpixel(max_x);
  int64_t py0 = floor_div_subpixel(min_y), py1 = floor_div_subpixel(max_y);
  px0 = px0 < 0 ? 0 : px0;
  py0 = py0 < row0 ? row0 : py0;
  px1 = px1 >= width ? width - 1 : px1;
  py1 = py1 >= row_end ? row_end - 1 : py1;
  const int strata_x = target.sampler.strata_x, strata_y = target.sampler.strata_y;
  for (int64_t py = py0; py <= py1; ++py) {
    // Only the strata the bound meets hold samples the micropolygon can cover (ascending s).
    const StratumSpan rows =
        strata_meeting(strata_y, min_y - py * kSubpixel, max_y - py * kSubpixel);
    for (int64_t px = px0; px <= px1; ++px) {
      const StratumSpan columns =
          strata_meeting(strata_x, min_x - px * kSubpixel, max_x - px * kSubpixel);
      // (window_sample_index, from locals: the visitor's stores may alias the target)
      const uint32_t base = uint32_t(((py - row0) * width + px) * spp);
      for (int ry = rows.c0; ry <= rows.c1; ++ry)
        for (int s = ry * strata_x + columns.c0; s <= ry * strata_x + columns.c1; ++s) {
          int32_t sx, sy;
          window_sample_position(target, base + uint32_t(s), px, py, s, sx, sy);
          ++tested;
          auto at_sample = [&](T z, const T* w) { visit(base + uint32_t(s), z, w); };
          cover_with_triangle(target, t0, sx, sy, at_sample);
          cover_with_triangle(target, t1, sx, sy, at_sample);
        }
    }
  }
  return tested;
}

// One sample of one micropolygon, as rasterize_micropolygon would see it: calls
// visit(depth, weights[4]) for each way the micropolygon covers sample `s` of pixel (px, py)
// at fixed-point position (sx, sy), in the order rasterize_micropolygon visits them (so the
// last call is the one its visitor would have seen last). Same integer coverage, top-left
// rule, depth formula and weights (the GPU's per-sample resolve uses it). Returns the number
// of calls.
template <typename T, typename Visitor>
REYES_HD int rasterize_micropolygon_sample(const RasterTarget& target,
                                           const RasterVertex<T> corner[4], bool cull_backfacing,
                                           bool flip, int64_t px, int64_t py, int32_t sx,
                                           int32_t sy, Visitor& visit) {
  if (!(corner[0].valid && corner[1].valid && corner[2].valid && corner[3].valid)) return 0;
  if (target.rasterizer == Rasterizer::kNearest) {
    int64_t cpx, cpy;
    T z;
    if (!nearest_footprint(target, corner, cull_backfacing, flip, cpx, cpy, z)) return 0;
    if (cpx != px || cpy != py) return 0;
    const T w[4] = {T(0.25), T(0.25), T(0.25), T(0.25)};
    visit(z, w);
    return 1;
  }
  // One triangle set up at a time (the device's per-sample resolve: two set up at once, as
  // raster_triangle would hold them, took 114 -> 171 registers and slowed it 1.9x).
  int calls = 0;
  for (int tri = 0; tri < 2; ++tri) {
    int idx[3];
    triangle_corners(tri, flip, idx);
    const RasterVertex<T> a = corner_at(corner, idx[0]), b = corner_at(corner, idx[1]),
                          c = corner_at(corner, idx[2]);
    EdgeTriangle t;
    if (!setup_triangle(a.p, b.p, c.p, cull_backfacing, t)) continue;
    // (A covered sample lies inside the triangle's bounding box, so the rasterizer's pixel
    // and strata loops would have reached it.)
    int64_t e[3];
    if (!triangle_covers(t, sx, sy, e)) continue;
    const T z3[3] = {a.z, b.z, c.z};
    T z = interpolate(t, e, z3);
    if (z < T(target.near_clip) || z > T(target.far_clip)) continue;
    T w[4];
    corner_weights(t, e, idx, w);
    visit(z, w);
    ++calls;
  }
  return calls;
}

}  // namespace reyes
