// Sampling a moving or defocused micropolygon (3D rasterization, the second half of the paper),
// written once for the host and the device. Each sample sees the micropolygon at its own time
// and through its own lens position: its corners are interpolated between the motion keys in
// camera space at the sample's time, projected, shifted by the thin lens, snapped to fixed
// point, and covered by the same integer edge functions and fill rule as the static rasterizer.
// The samples tested are those of the micropolygon's region: its raster bound over the shutter
// plus the circle of confusion over its depth range.
#pragma once

#include <cmath>
#include <cstdint>

#include "reyes/core/camera.h"
#include "reyes/core/fixed_point.h"
#include "reyes/core/motion.h"
#include "reyes/core/rasterize.h"

namespace reyes {

// The time and lens position of one sample (lens already on the unit disk).
struct SampleTimeLens {
  float time, lens_x, lens_y;
};

REYES_HDI SampleTimeLens sample_time_lens(const RasterTarget& target, int px, int py, int s) {
  const float* e = target.time_lens + size_t(window_time_lens_index(target, px, py, s)) * 3;
  return SampleTimeLens{e[0], e[1], e[2]};
}

// Tabulated entry `index` of the time/lens pattern of a window whose first frame row is row0
// (what RasterTarget::time_lens holds).
REYES_HDI SampleTimeLens time_lens_entry(const SamplerParams& p, int width, uint64_t index,
                                         int row0 = 0) {
  int px, py, s;
  time_lens_pixel(p, width, index, px, py, s, row0);
  const SampleRecord r = make_sample(p, px, py, s);
  SampleTimeLens e;
  e.time = r.time;
  concentric_disk(r.lens_u, r.lens_v, e.lens_x, e.lens_y);
  return e;
}

// One corner as a sample sees it, before snapping: its camera-space position `p` at the
// sample's time, projected and shifted through the sample's lens position; z the camera depth.
// (The error model's per-sample bounds place corners with it too.)
template <typename T>
REYES_HDI Vec3<T> lens_raster_position(const CameraT<T>& cam, const Vec3<T>& p,
                                       const SampleTimeLens& tl) {
  Vec3<T> r = project_to_raster(cam, p);
  if (cam.has_lens() && p.z > T(0)) {
    T dx, dy;
    lens_shift_raster(cam, p.z, T(tl.lens_x), T(tl.lens_y), dx, dy);
    r.x += dx;
    r.y += dy;
  }
  return r;
}

// The micropolygon's four corners as the sample sees them: interpolated at its time, projected,
// shifted through its lens position, snapped. A corner at or behind the eye is invalid.
template <int K, typename T>
REYES_HDI void moving_corners(const CameraT<T>& cam, const MotionKeys& motion,
                              const Vec3<T> (&P)[4][K], const SampleTimeLens& tl,
                              RasterVertex<T> out[4]) {
  int seg = 0;
  float w = 0.0f;
  motion_segment(motion, tl.time, seg, w);
  for (int q = 0; q < 4; ++q) {
    const Vec3<T> p = K == 1 ? P[q][0] : interpolate_keys(P[q], seg, w);
    const Vec3<T> r = lens_raster_position(cam, p, tl);
    out[q].z = p.z;
    out[q].valid = p.z > T(0) && snap_to_fixed(r.x, r.y, out[q].p);
    if (!out[q].valid) out[q].p.x = out[q].p.y = 0;
  }
}

// The region a moving micropolygon can reach over the shutter and the lens, in raster pixels:
// the bound of its corners' keys (a point moving linearly in camera space in front of the eye
// projects to a segment between its keys' images) grown by the circle of confusion over the
// corners' depth range, and half a fixed-point unit for the snapping. False when a key is at or
// behind the eye or outside the guard band (the micropolygon is skipped and counted).
template <int K, typename T>
REYES_HDI bool moving_region(const CameraT<T>& cam, const Vec3<T> (&P)[4][K], T& x0, T& y0, T& x1,
                             T& y1) {
  T zmin = P[0][0].z, zmax = P[0][0].z;
  for (int q = 0; q < 4; ++q)
    for (int k = 0; k < K; ++k) {
      const Vec3<T>& p = P[q][k];
      if (!(p.z > T(0))) return false;
      zmin = p.z < zmin ? p.z : zmin;
      zmax = p.z > zmax ? p.z : zmax;
      const Vec3<T> r = project_to_raster(cam, p);
      if (!(std::fabs(r.x) < T(kGuardBandPixels) && std::fabs(r.y) < T(kGuardBandPixels)))
        return false;
      if (q == 0 && k == 0) {
        x0 = x1 = r.x;
        y0 = y1 = r.y;
      }
      x0 = r.x < x0 ? r.x : x0;
      x1 = r.x > x1 ? r.x : x1;
      y0 = r.y < y0 ? r.y : y0;
      y1 = r.y > y1 ? r.y : y1;
    }
  T cx, cy;
  circle_of_confusion_raster(cam, zmin, zmax, cx, cy);
  const T snap = T(1) / T(kSubpixel);
  x0 -= cx + snap, x1 += cx + snap;
  y0 -= cy + snap, y1 += cy + snap;
  return true;
}

// Whether a region's rows [y0, y1] (raster pixels) meet the window's (a bucket row, a GPU band).
template <typename T>
REYES_HDI bool region_meets_window(const RasterTarget& target, T y0, T y1) {
  return int64_t(std::floor(y1)) >= target.row0 && int64_t(std::floor(y0)) < window_end(target);
}

// The fixed-point bound of a placed micropolygon's four corners; each of its triangles' own
// bounds lies inside it.
struct CornerBound {
  int64_t x0, y0, x1, y1;
};

template <typename T>
REYES_HDI CornerBound corner_bound(const RasterVertex<T> c[4]) {
  CornerBound b{c[0].p.x, c[0].p.y, c[0].p.x, c[0].p.y};
  for (int q = 1; q < 4; ++q) {
    b.x0 = c[q].p.x < b.x0 ? c[q].p.x : b.x0;
    b.x1 = c[q].p.x > b.x1 ? c[q].p.x : b.x1;
    b.y0 = c[q].p.y < b.y0 ? c[q].p.y : b.y0;
    b.y1 = c[q].p.y > b.y1 ? c[q].p.y : b.y1;
  }
  return b;
}

// Coverage of one sample at fixed-point (sx, sy) by a micropolygon with these corners and
// their bound (the bounding-box rasterizer's integer test): calls visit(depth, weights[4]) for
// each triangle that covers it, in the order rasterize_micropolygon visits them. Returns the
// number of calls.
template <typename T, typename Visitor>
REYES_HDI int cover_sample(const RasterTarget& target, const RasterVertex<T> corner[4],
                           const CornerBound& bound, bool cull_backfacing, bool flip, int32_t sx,
                           int32_t sy, Visitor& visit) {
  if (!(corner[0].valid && corner[1].valid && corner[2].valid && corner[3].valid)) return 0;
  // Most samples of a moving micropolygon's region miss its image at their own time: reject
  // those outside the corners' bound before the edge set-up (a triangle's own bound, tested
  // below, lies inside it, so this changes no result).
  if (sx < bound.x0 || sx > bound.x1 || sy < bound.y0 || sy > bound.y1) return 0;
  // One triangle set up at a time, in registers (see rasterize_micropolygon_sample).
  int calls = 0;
  for (int tri = 0; tri < 2; ++tri) {
    int idx[3];
    triangle_corners(tri, flip, idx);
    const RasterVertex<T> a = corner_at(corner, idx[0]), b = corner_at(corner, idx[1]),
                          c = corner_at(corner, idx[2]);
    EdgeTriangle t;
    if (!setup_triangle(a.p, b.p, c.p, cull_backfacing, t)) continue;
    if (sx < t.min_x || sx > t.max_x || sy < t.min_y || sy > t.max_y) continue;
    int64_t e[3];
    if (!triangle_covers(t, sx, sy, e)) continue;
    const T z3[3] = {a.z, b.z, c.z};
    const T z = interpolate(t, e, z3);
    if (z < T(target.near_clip) || z > T(target.far_clip)) continue;
    T w[4];
    corner_weights(t, e, idx, w);
    visit(z, w);
    ++calls;
  }
  return calls;
}

// The same for corners placed for this one sample: their bound computed here.
template <typename T, typename Visitor>
REYES_HDI int cover_sample(const RasterTarget& target, const RasterVertex<T> corner[4],
                           bool cull_backfacing, bool flip, int32_t sx, int32_t sy,
                           Visitor& visit) {
  return cover_sample(target, corner, corner_bound(corner), cull_backfacing, flip, sx, sy, visit);
}

// The coherent and repetitive strategies' pattern cell: k x k pixels whose sample s shares one
// time and lens position (k = 1: coherent, every pixel alike).
REYES_HDI int pattern_cell_size(const SamplerParams& p) {
  return p.time_lens == TimeLensStrategy::kCoherent ? 1 : (p.repeat_tile > 0 ? p.repeat_tile : 1);
}

// Whether pixels of cell column (or row) c occur in [lo, hi], cells k pixels apart.
REYES_HDI bool cell_reached(int64_t c, int64_t lo, int64_t hi, int k) {
  return hi - lo + 1 >= k || ((c - lo) % k + k) % k <= hi - lo;
}

// The pixels of pattern cell (cx, cy), every k-th, whose sample s can lie in the bound of a
// micropolygon placed for that cell's sample s, clamped to the window.
struct CellPixels {
  int64_t px0, py0, px1, py1;
  int k;
  REYES_HDI int64_t columns() const { return px1 < px0 ? 0 : (px1 - px0) / k + 1; }
  REYES_HDI int64_t rows() const { return py1 < py0 ? 0 : (py1 - py0) / k + 1; }
  REYES_HDI int64_t count() const { return columns() * rows(); }
};

REYES_HDI CellPixels cell_pixels(const RasterTarget& target, const CornerBound& b, int cx, int cy,
                                 int k, const StratumBox& box) {
  CellPixels r;
  r.k = k;
  // Only pixels whose sample s can lie in the bound: its stratum's offsets (box, from
  // stratum_box(sampler, s)), shifted by the pixel, must meet the bound (a narrower range than
  // the pixels the bound touches).
  r.px0 = floor_div_subpixel(b.x0 - box.hi_x + kSubpixel - 1);
  r.px1 = floor_div_subpixel(b.x1 - box.lo_x);
  r.py0 = floor_div_subpixel(b.y0 - box.hi_y + kSubpixel - 1);
  r.py1 = floor_div_subpixel(b.y1 - box.lo_y);
  r.px0 = r.px0 < 0 ? 0 : r.px0;
  r.py0 = r.py0 < target.row0 ? target.row0 : r.py0;
  r.px1 = r.px1 >= target.width ? target.width - 1 : r.px1;
  r.py1 = r.py1 >= window_end(target) ? window_end(target) - 1 : r.py1;
  // The first pixel of this cell at or after the bound's corner.
  r.px0 += ((int64_t(cx) - r.px0 % k) % k + k) % k;
  r.py0 += ((int64_t(cy) - r.py0 % k) % k + k) % k;
  return r;
}

// The raster bound of a micropolygon's corners over the part [t0, t1] of the shutter, without
// the lens, and their depth range: the bound of the corners at t0, at t1 and at every key
// between (positions are piecewise linear in time).
template <typename T>
struct SliceBound {
  T x0, y0, x1, y1, zmin, zmax;
};

template <int K, typename T>
REYES_HDI SliceBound<T> moving_slice_bound(const CameraT<T>& cam, const MotionKeys& motion,
                                           const Vec3<T> (&P)[4][K], float t0, float t1) {
  SliceBound<T> b{};
  bool first = true;
  auto add = [&](const Vec3<T>& p) {
    const Vec3<T> r = project_to_raster(cam, p);
    if (first) {
      b.x0 = b.x1 = r.x, b.y0 = b.y1 = r.y, b.zmin = b.zmax = p.z;
      first = false;
    }
    b.x0 = r.x < b.x0 ? r.x : b.x0;
    b.x1 = r.x > b.x1 ? r.x : b.x1;
    b.y0 = r.y < b.y0 ? r.y : b.y0;
    b.y1 = r.y > b.y1 ? r.y : b.y1;
    b.zmin = p.z < b.zmin ? p.z : b.zmin;
    b.zmax = p.z > b.zmax ? p.z : b.zmax;
  };
  int seg0, seg1;
  float w0, w1;
  motion_segment(motion, t0, seg0, w0);
  motion_segment(motion, t1, seg1, w1);
  for (int q = 0; q < 4; ++q) {
    add(interpolate_keys(P[q], seg0, w0));
    add(interpolate_keys(P[q], seg1, w1));
    for (int k = 1; k < K; ++k)  // (bounded by K, not motion.count: registers, not memory)
      if (k < motion.count && motion.time[k] > t0 && motion.time[k] < t1) add(P[q][k]);
  }
  return b;
}

// The region over a slice of the shutter: the slice's bound grown as in moving_region.
template <typename T>
REYES_HDI void slice_region(const CameraT<T>& cam, const SliceBound<T>& b, T& x0, T& y0, T& x1,
                            T& y1) {
  T cx, cy;
  circle_of_confusion_raster(cam, b.zmin, b.zmax, cx, cy);
  const T snap = T(1) / T(kSubpixel);
  x0 = b.x0 - (cx + snap), x1 = b.x1 + (cx + snap);
  y0 = b.y0 - (cy + snap), y1 = b.y1 + (cy + snap);
}

// Where one sample can see a defocused micropolygon through its own lens position, for the
// random strategy (whose region holds the whole circle of confusion, most of it empty for any
// one lens position). A corner at depth z in the slice's range is shifted by lens_factor(z)
// times the lens position; lens_factor and the shift's products are monotone in floating
// point, so the shift lies between its values at the range's ends, and the corner, before
// snapping, in the slice's bound (grown by the snapping margin) moved by that interval. The
// test costs four products against moving_corners' four interpolations and projections.
template <typename T>
struct LensReach {
  T x0, y0, x1, y1;  // the slice's bound without the lens, grown by the snapping margin
  T k_near, k_far;   // lens_factor at the depth range's ends
  T scale_x, scale_y;
};

template <typename T>
REYES_HDI LensReach<T> lens_reach(const CameraT<T>& cam, const SliceBound<T>& b) {
  const T snap = T(1) / T(kSubpixel);
  return LensReach<T>{b.x0 - snap,
                      b.y0 - snap,
                      b.x1 + snap,
                      b.y1 + snap,
                      lens_factor(cam, b.zmin),
                      lens_factor(cam, b.zmax),
                      raster_scale_x(cam),
                      raster_scale_y(cam)};
}

// Whether fixed-point sample (sx, sy) with lens position tl lies outside the bound of every
// corner the reach allows, snapped by snap_to_fixed's rounding (no corner bound can then hold it).
template <typename T>
REYES_HDI bool outside_lens_reach(const LensReach<T>& r, const SampleTimeLens& tl, int32_t sx,
                                  int32_t sy) {
  const T lx = T(tl.lens_x), ly = T(tl.lens_y);
  const T ax = mul_rn(r.k_near * lx, r.scale_x), bx = mul_rn(r.k_far * lx, r.scale_x);
  const T ay = mul_rn(-r.k_near * ly, r.scale_y), by = mul_rn(-r.k_far * ly, r.scale_y);
  const T x_lo = snapped_units(r.x0 + (ax < bx ? ax : bx));
  const T x_hi = snapped_units(r.x1 + (ax < bx ? bx : ax));
  const T y_lo = snapped_units(r.y0 + (ay < by ? ay : by));
  const T y_hi = snapped_units(r.y1 + (ay < by ? by : ay));
  return T(sx) < x_lo || T(sx) > x_hi || T(sy) < y_lo || T(sy) > y_hi;
}

// The random strategy's pieces, shared by rasterize_moving_micropolygon (a micropolygon's tests
// in order, CPU) and the GPU's random loop (a warp's tests shared out over its lanes).

// The window's pixels a region covers, every one (a CellPixels with k = 1; none when empty).
template <typename T>
REYES_HDI CellPixels region_pixels(const RasterTarget& target, T x0, T y0, T x1, T y1) {
  CellPixels r;
  r.k = 1;
  r.px0 = int64_t(std::floor(x0)), r.px1 = int64_t(std::floor(x1));
  r.py0 = int64_t(std::floor(y0)), r.py1 = int64_t(std::floor(y1));
  r.px0 = r.px0 < 0 ? 0 : r.px0;
  r.py0 = r.py0 < target.row0 ? target.row0 : r.py0;
  r.px1 = r.px1 >= target.width ? target.width - 1 : r.px1;
  r.py1 = r.py1 >= window_end(target) ? window_end(target) - 1 : r.py1;
  return r;
}

// Slice j of the shutter's spp slices: its region and, with a lens, its reach.
template <int K, typename T>
REYES_HDI void random_slice(const CameraT<T>& cam, const MotionKeys& motion,
                            const Vec3<T> (&P)[4][K], int j, int spp, bool lens, T& x0, T& y0,
                            T& x1, T& y1, LensReach<T>& reach) {
  const float t0 = float(j) / float(spp), t1 = float(j + 1) / float(spp);
  const SliceBound<T> b = moving_slice_bound<K>(cam, motion, P, t0, t1);
  slice_region(cam, b, x0, y0, x1, y1);
  if (lens) reach = lens_reach(cam, b);
}

// The sample of pixel (px, py) whose time falls in shutter slice j (a sliced frame tests only
// that one there).
REYES_HDI int slice_sample(const RasterTarget& target, int64_t px, int64_t py, int j) {
  return int(target.time_stratum_sample[window_time_lens_index(target, int(px), int(py), j)]);
}

// Sample s of pixel (px, py) as the random strategy tests it: where it lies in the window's
// buffers, its fixed-point position, its time and lens position.
struct RandomSample {
  uint32_t index;
  int32_t sx, sy;
  SampleTimeLens tl;
};

REYES_HDI RandomSample random_sample(const RasterTarget& target, int64_t px, int64_t py, int s) {
  RandomSample r;
  r.index = window_sample_index(target, px, py, s);
  window_sample_position(target, r.index, px, py, s, r.sx, r.sy);
  r.tl = sample_time_lens(target, int(px), int(py), s);
  return r;
}

// Places the micropolygon as sample r sees it and covers r: calls visit(r.index, depth,
// weights[4]) for each triangle covering it.
template <int K, typename T, typename Visitor>
REYES_HDI void cover_random_sample(const RasterTarget& target, const CameraT<T>& cam,
                                   const MotionKeys& motion, const Vec3<T> (&P)[4][K],
                                   const RandomSample& r, bool cull_backfacing, bool flip,
                                   Visitor& visit) {
  RasterVertex<T> c[4];
  moving_corners<K>(cam, motion, P, r.tl, c);
  auto at_sample = [&](T z, const T* w) { visit(r.index, z, w); };
  cover_sample(target, c, cull_backfacing, flip, r.sx, r.sy, at_sample);
}

// The 3D rasterizer. Which samples it tests depends on the strategy, never which it covers:
// - coherent and repetitive: every pixel of a pattern cell (all pixels, or those a repeat_tile
//   apart) gives sample s the same time and lens position, so the micropolygon is placed once per
//   (cell, s) and tested only in the pixels of that cell its image's bound touches: as cheap as
//   overlaying spp static images;
// - random: every sample has its own time and lens position, so the micropolygon's region over
//   the shutter and the lens is searched; a moving frame goes through the shutter in spp slices,
//   testing in each slice's region only the one sample per pixel whose time falls in it
//   (target.time_stratum_sample): a fast micropolygon's region over the whole shutter is mostly
//   empty at any one time; and with a lens, a sample outside the slice's bound moved by the
//   shift its own lens position allows is rejected before the corners are placed (LensReach).
// Calls visit(sample_index, depth, weights[4]) for each covered sample; returns the number of
// samples tested (covered / tested is the sample-test efficiency).
template <int K, typename T, typename Visitor>
REYES_HD uint32_t rasterize_moving_micropolygon(const RasterTarget& target, const CameraT<T>& cam,
                                                const MotionKeys& motion, const Vec3<T> (&P)[4][K],
                                                bool cull_backfacing, bool flip, Visitor& visit) {
  T x0, y0, x1, y1;
  if (!moving_region<K>(cam, P, x0, y0, x1, y1)) return 0;
  // Nothing to place in a window (a bucket row, a GPU band) the region misses.
  if (!region_meets_window(target, y0, y1)) return 0;
  const int spp = target.sampler.spp();
  const TimeLensStrategy strategy = target.sampler.time_lens;
  uint32_t tested = 0;
  if (strategy != TimeLensStrategy::kRandom) {
    const int k = pattern_cell_size(target.sampler);
    // Pixels the micropolygon can reach at all (its region over the shutter and the lens).
    const int64_t rx0 = int64_t(std::floor(x0)), rx1 = int64_t(std::floor(x1));
    const int64_t ry0 = int64_t(std::floor(y0)), ry1 = int64_t(std::floor(y1));
    for (int cy = 0; cy < k; ++cy)
      for (int cx = 0; cx < k; ++cx) {
        if (!cell_reached(cx, rx0, rx1, k) || !cell_reached(cy, ry0, ry1, k)) continue;
        for (int s = 0; s < spp; ++s) {
          RasterVertex<T> c[4];
          moving_corners<K>(cam, motion, P, sample_time_lens(target, cx, cy, s), c);
          if (!(c[0].valid && c[1].valid && c[2].valid && c[3].valid)) continue;
          const CornerBound b = corner_bound(c);
          const CellPixels r = cell_pixels(target, b, cx, cy, k, stratum_box(target.sampler, s));
          for (int64_t py = r.py0; py <= r.py1; py += k)
            for (int64_t px = r.px0; px <= r.px1; px += k) {
              int32_t sx, sy;
              const uint32_t i = window_sample_index(target, px, py, s);
              window_sample_position(target, i, px, py, s, sx, sy);
              ++tested;
              auto at_sample = [&](T z, const T* w) { visit(i, z, w); };
              cover_sample(target, c, b, cull_backfacing, flip, sx, sy, at_sample);
            }
        }
      }
    return tested;
  }
  const bool sliced = motion.count > 1 && target.time_stratum_sample;
  const int slices = sliced ? spp : 1;
  const bool lens = cam.has_lens();
  LensReach<T> reach{};
  if (lens && !sliced) reach = lens_reach(cam, moving_slice_bound<K>(cam, motion, P, 0.0f, 1.0f));
  for (int j = 0; j < slices; ++j) {
    if (sliced) random_slice<K>(cam, motion, P, j, spp, lens, x0, y0, x1, y1, reach);
    const CellPixels r = region_pixels(target, x0, y0, x1, y1);
    for (int64_t py = r.py0; py <= r.py1; ++py) {
      for (int64_t px = r.px0; px <= r.px1; ++px) {
        const int s_begin = sliced ? slice_sample(target, px, py, j) : 0;
        const int s_end = sliced ? s_begin + 1 : spp;
        for (int s = s_begin; s < s_end; ++s) {
          const RandomSample rs = random_sample(target, px, py, s);
          ++tested;
          if (lens && outside_lens_reach(reach, rs.tl, rs.sx, rs.sy)) continue;
          cover_random_sample<K>(target, cam, motion, P, rs, cull_backfacing, flip, visit);
        }
      }
    }
  }
  return tested;
}

// One sample of a moving micropolygon, as rasterize_moving_micropolygon sees it (the GPU's
// per-sample resolve and the oracle's exact check): calls visit(depth, weights[4]) for each
// triangle covering sample s of pixel (px, py) at (sx, sy). Returns the number of calls.
template <int K, typename T, typename Visitor>
REYES_HD int rasterize_moving_sample(const RasterTarget& target, const CameraT<T>& cam,
                                     const MotionKeys& motion, const Vec3<T> (&P)[4][K],
                                     bool cull_backfacing, bool flip, int px, int py, int s,
                                     int32_t sx, int32_t sy, Visitor& visit) {
  RasterVertex<T> c[4];
  moving_corners<K>(cam, motion, P, sample_time_lens(target, px, py, s), c);
  return cover_sample(target, c, cull_backfacing, flip, sx, sy, visit);
}

}  // namespace reyes
