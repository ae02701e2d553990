// Bound and the split-or-dice decision for one patch (docs/architecture.md, the stage contract).
// The same function decides on the host and on the device, so both build the same split tree.
#pragma once

#include <cmath>
#include <cstdint>

#include "reyes/core/bezier.h"
#include "reyes/core/camera.h"

namespace reyes {

template <typename T>
struct SplitParams {
  CameraT<T> camera;
  T micropolygon_side = T(1);  // sqrt(shading rate), in pixels
  int grid_size = 256;         // most micropolygons per grid
  int eye_split_limit = 10;
  int max_depth = 48;     // total splits; past it the patch is diced at a clamped rate
  T cull_padding = T(2);  // pixels added around the screen: filter radius and a margin
  // Neighbouring grids agree on every shared edge (reyes/core/crack_free.h); false: each leaf
  // is diced at its own rate, as before, and cracks can open between them.
  bool crack_free = true;
};

enum class BoundAction : int32_t {
  kDice = 0,
  kSplitU = 1,
  kSplitV = 2,
  kCullFrustum = 3,
  kEyeSplitU = 4,
  kEyeSplitV = 5,
  kEyeSplitDrop = 6,
};

template <typename T>
struct BoundDecision {
  BoundAction action;
  int nu, nv;
  bool forced;
  T metric_u, metric_v;
  T raster_min_x, raster_min_y, raster_max_x, raster_max_y;  // when projected
};

// Control-polygon extent along u (rows) and v (columns) in camera space; chooses the
// direction of an eye split.
template <typename T>
REYES_HD void camera_extent(const BezierPatch<T>& p, T& along_u, T& along_v) {
  along_u = T(0);
  along_v = T(0);
  for (int k = 0; k < 4; ++k) {
    T lu = T(0), lv = T(0);
    for (int i = 0; i < 3; ++i) {
      lu += length(p.at(k, i + 1) - p.at(k, i));
      lv += length(p.at(i + 1, k) - p.at(i, k));
    }
    along_u = lu > along_u ? lu : along_u;
    along_v = lv > along_v ? lv : along_v;
  }
}

// Segments of a crack-free edge of this level (reyes/core/crack_free.h): 2^level, or 1 for a
// piece of one segment (level < 0).
REYES_HDI int edge_segments(int level) {
  return level > 0 ? (1 << level) : 1;
}
REYES_HDI int edge_level_segments_max(int a, int b) {
  return edge_segments(a > b ? a : b);
}

template <typename T>
REYES_HDI T planar_distance(const Vec3<T>& a, const Vec3<T>& b) {
  T dx = b.x - a.x, dy = b.y - a.y;
  return std::sqrt(dx * dx + dy * dy);
}

// Grows the raster bound [x0,x1]x[y0,y1] by the projection of the keys' camera-space box grown
// by `r` in every direction. The box lies in front of the eye (the caller checked its depth),
// so its projection is bounded by its corners' (x/z and y/z are extreme at a vertex).
template <typename T>
REYES_HD void grow_raster_bound_by_displacement(const BezierPatch<T>* keys, int key_count, T r,
                                                const CameraT<T>& cam, T& x0, T& x1, T& y0, T& y1) {
  Vec3<T> lo = keys[0].p[0], hi = keys[0].p[0];
  for (int k = 0; k < key_count; ++k)
    for (int i = 0; i < 16; ++i) {
      const Vec3<T>& p = keys[k].p[i];
      lo = Vec3<T>(p.x < lo.x ? p.x : lo.x, p.y < lo.y ? p.y : lo.y, p.z < lo.z ? p.z : lo.z);
      hi = Vec3<T>(p.x > hi.x ? p.x : hi.x, p.y > hi.y ? p.y : hi.y, p.z > hi.z ? p.z : hi.z);
    }
  for (int c = 0; c < 8; ++c) {
    const Vec3<T> corner((c & 1) ? hi.x + r : lo.x - r, (c & 2) ? hi.y + r : lo.y - r,
                         (c & 4) ? hi.z + r : lo.z - r);
    const Vec3<T> q = project_to_raster(cam, corner);
    x0 = q.x < x0 ? q.x : x0;
    x1 = q.x > x1 ? q.x : x1;
    y0 = q.y < y0 ? q.y : y0;
    y1 = q.y > y1 ? q.y : y1;
  }
}

// The decision for a patch given at K motion keys: the bound is the union of the keys' control
// hulls (positions move linearly between keys, so the surface stays inside it over the whole
// shutter), grown by the largest circle of confusion over its depth range; the dice rate is the
// largest over the keys, so every key is diced alike.
// `edge_levels` (crack-free dicing; null: none): the grid's rate along each edge is at least
// the edge's segment count (reyes/core/crack_free.h).
// `displacement_bound` (camera space): how far displacement may move the surface; the bound is
// the hull grown by it (the dice rate stays the undisplaced surface's).
template <int K, typename T>
REYES_HD BoundDecision<T> decide_bound_keys(const BezierPatch<T>* keys, int depth, int eye_splits,
                                            const SplitParams<T>& params,
                                            const int8_t* edge_levels = nullptr,
                                            T displacement_bound = T(0)) {
  BoundDecision<T> d;
  d.action = BoundAction::kCullFrustum;
  d.nu = d.nv = 0;
  d.forced = false;
  d.metric_u = d.metric_v = T(0);
  d.raster_min_x = d.raster_min_y = d.raster_max_x = d.raster_max_y = T(0);
  const CameraT<T>& cam = params.camera;

  // Depth range of the control hulls (conservative: the surface lies inside them).
  T zmin = keys[0].p[0].z, zmax = keys[0].p[0].z;
  for (int k = 0; k < K; ++k)
    for (int i = k == 0 ? 1 : 0; i < 16; ++i) {
      zmin = keys[k].p[i].z < zmin ? keys[k].p[i].z : zmin;
      zmax = keys[k].p[i].z > zmax ? keys[k].p[i].z : zmax;
    }
  const bool displaced = displacement_bound > T(0);
  if (displaced) zmin -= displacement_bound, zmax += displacement_bound;
  if (!(zmax >= cam.near_clip) || !(zmin <= cam.far_clip)) return d;  // also catches NaN
  if (cam.projection == Projection::kPerspective && zmin < cam.near_clip) {
    // Crosses the near (eye) plane: cannot be projected, so split it, up to the limit.
    if (eye_splits >= params.eye_split_limit) {
      d.action = BoundAction::kEyeSplitDrop;
      return d;
    }
    T eu, ev;
    camera_extent(keys[0], eu, ev);
    for (int k = 1; k < K; ++k) {
      T ku, kv;
      camera_extent(keys[k], ku, kv);
      eu = ku > eu ? ku : eu;
      ev = kv > ev ? kv : ev;
    }
    d.action = eu >= ev ? BoundAction::kEyeSplitU : BoundAction::kEyeSplitV;
    return d;
  }

  T x0 = T(0), x1 = T(0), y0 = T(0), y1 = T(0);
  T len_u = T(0), len_v = T(0);
  for (int k = 0; k < K; ++k) {
    Vec3<T> r[16];
    for (int i = 0; i < 16; ++i) r[i] = project_to_raster(cam, keys[k].p[i]);
    if (k == 0) x0 = x1 = r[0].x, y0 = y1 = r[0].y;
    for (int i = k == 0 ? 1 : 0; i < 16; ++i) {
      x0 = r[i].x < x0 ? r[i].x : x0;
      x1 = r[i].x > x1 ? r[i].x : x1;
      y0 = r[i].y < y0 ? r[i].y : y0;
      y1 = r[i].y > y1 ? r[i].y : y1;
    }
    // Dice rate from the projected control polygon: longest row (u) and column (v).
    for (int row = 0; row < 4; ++row) {
      T lu = T(0), lv = T(0);
      for (int i = 0; i < 3; ++i) {
        lu += planar_distance(r[row * 4 + i], r[row * 4 + i + 1]);
        lv += planar_distance(r[i * 4 + row], r[(i + 1) * 4 + row]);
      }
      len_u = lu > len_u ? lu : len_u;
      len_v = lv > len_v ? lv : len_v;
    }
  }
  if (displaced)
    grow_raster_bound_by_displacement(keys, K, displacement_bound, cam, x0, x1, y0, y1);
  d.raster_min_x = x0, d.raster_max_x = x1, d.raster_min_y = y0, d.raster_max_y = y1;
  T pad_x = params.cull_padding, pad_y = params.cull_padding;
  if (cam.has_lens()) {
    T cx, cy;
    circle_of_confusion_raster(cam, zmin, zmax, cx, cy);
    pad_x += cx;
    pad_y += cy;
  }
  if (x1 < -pad_x || y1 < -pad_y || x0 > T(cam.xres) + pad_x || y0 > T(cam.yres) + pad_y) return d;

  const T kMaxMetric = T(1 << 20);
  T mu = len_u / params.micropolygon_side, mv = len_v / params.micropolygon_side;
  mu = mu < kMaxMetric ? mu : kMaxMetric;
  mv = mv < kMaxMetric ? mv : kMaxMetric;
  d.metric_u = mu;
  d.metric_v = mv;
  int nu = int(std::ceil(mu)), nv = int(std::ceil(mv));
  nu = nu < 1 ? 1 : nu;
  nv = nv < 1 ? 1 : nv;
  if (edge_levels) {
    const int eu = edge_level_segments_max(edge_levels[0], edge_levels[2]);
    const int ev = edge_level_segments_max(edge_levels[1], edge_levels[3]);
    nu = nu > eu ? nu : eu;
    nv = nv > ev ? nv : ev;
    mu = mu > T(eu) ? mu : T(eu);  // so the split halves what forces the rate
    mv = mv > T(ev) ? mv : T(ev);
  }
  if (int64_t(nu) * int64_t(nv) <= int64_t(params.grid_size)) {
    d.action = BoundAction::kDice;
    d.nu = nu;
    d.nv = nv;
    return d;
  }
  if (depth >= params.max_depth) {
    // Bounded recursion: dice anyway, scaling the rate down to fit the grid size.
    while (int64_t(nu) * int64_t(nv) > int64_t(params.grid_size)) {
      if (nu >= nv)
        nu = (nu + 1) / 2;
      else
        nv = (nv + 1) / 2;
    }
    d.action = BoundAction::kDice;
    d.nu = nu;
    d.nv = nv;
    d.forced = true;
    return d;
  }
  d.action = mu >= mv ? BoundAction::kSplitU : BoundAction::kSplitV;
  return d;
}

// A static patch: the decision of its single key.
template <typename T>
REYES_HD BoundDecision<T> decide_bound(const BezierPatch<T>& patch, int depth, int eye_splits,
                                       const SplitParams<T>& params) {
  return decide_bound_keys<1>(&patch, depth, eye_splits, params);
}

}  // namespace reyes
