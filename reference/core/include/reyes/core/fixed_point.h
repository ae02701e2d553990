// Fixed-point raster coordinates and integer edge functions with a top-left fill rule, so
// coverage is decided by integers, not by the order of float operations (docs/architecture.md,
// determinism rules).
#pragma once

#include <cmath>
#include <cstdint>

#include "reyes/core/hd.h"
#include "reyes/core/rounded.h"

namespace reyes {

constexpr int kSubpixelBits = 8;
constexpr int32_t kSubpixel = 1 << kSubpixelBits;  // fixed-point units per pixel
// Vertices farther than this from the origin (in pixels) are outside the guard band: the
// micropolygon is skipped and counted, which keeps every edge-function product inside int64.
constexpr double kGuardBandPixels = 1 << 20;

struct FixedPoint2 {
  int64_t x, y;
};

// A raster coordinate rounded to the nearest fixed-point unit, as a float (monotone in v).
template <typename T>
REYES_HDI T snapped_units(T v) {
  return std::floor(v * T(kSubpixel) + T(0.5));
}

// Round to nearest fixed-point unit; false when outside the guard band (or NaN).
template <typename T>
REYES_HDI bool snap_to_fixed(T x, T y, FixedPoint2& out) {
  if (!(std::fabs(x) < T(kGuardBandPixels) && std::fabs(y) < T(kGuardBandPixels))) return false;
  out.x = int64_t(snapped_units(x));
  out.y = int64_t(snapped_units(y));
  return true;
}

// Twice the signed area of (a, b, p), y down: positive when p is to the left of a->b as seen
// on the screen.
REYES_HDI int64_t edge_function(FixedPoint2 a, FixedPoint2 b, int64_t px, int64_t py) {
  return (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
}

// Top-left ownership of an edge of a triangle with positive edge functions inside: a sample
// exactly on a shared edge belongs to exactly one of the two triangles, because the edge is
// traversed in opposite directions by them and exactly one of d, -d is owned.
REYES_HDI bool edge_owned(FixedPoint2 a, FixedPoint2 b) {
  int64_t dx = b.x - a.x, dy = b.y - a.y;
  return dy < 0 || (dy == 0 && dx > 0);
}

// A triangle ready for coverage tests: vertices ordered so the area is positive.
struct EdgeTriangle {
  FixedPoint2 v[3];
  int64_t area;     // twice the area, > 0
  int order[3];     // which input vertex each of v[] is
  int64_t bias[3];  // 0 if edge i (opposite vertex i) is owned, else 1
  int64_t min_x, min_y, max_x, max_y;
};

// Returns false for degenerate (zero-area) triangles. With `cull_negative` set (Sides 1 and the
// triangle faces away) a negative-area triangle is rejected instead of flipped.
REYES_HDI bool setup_triangle(FixedPoint2 a, FixedPoint2 b, FixedPoint2 c, bool cull_negative,
                              EdgeTriangle& t) {
  int64_t area = edge_function(a, b, c.x, c.y);
  if (area == 0) return false;
  if (area < 0) {
    if (cull_negative) return false;
    t.v[0] = a, t.v[1] = c, t.v[2] = b;
    t.order[0] = 0, t.order[1] = 2, t.order[2] = 1;
    area = -area;
  } else {
    t.v[0] = a, t.v[1] = b, t.v[2] = c;
    t.order[0] = 0, t.order[1] = 1, t.order[2] = 2;
  }
  t.area = area;
  // Edge i is opposite vertex i: edge 0 = v1->v2, edge 1 = v2->v0, edge 2 = v0->v1.
  t.bias[0] = edge_owned(t.v[1], t.v[2]) ? 0 : 1;
  t.bias[1] = edge_owned(t.v[2], t.v[0]) ? 0 : 1;
  t.bias[2] = edge_owned(t.v[0], t.v[1]) ? 0 : 1;
  t.min_x = t.v[0].x < t.v[1].x ? (t.v[0].x < t.v[2].x ? t.v[0].x : t.v[2].x)
                                : (t.v[1].x < t.v[2].x ? t.v[1].x : t.v[2].x);
  t.max_x = t.v[0].x > t.v[1].x ? (t.v[0].x > t.v[2].x ? t.v[0].x : t.v[2].x)
                                : (t.v[1].x > t.v[2].x ? t.v[1].x : t.v[2].x);
  t.min_y = t.v[0].y < t.v[1].y ? (t.v[0].y < t.v[2].y ? t.v[0].y : t.v[2].y)
                                : (t.v[1].y < t.v[2].y ? t.v[1].y : t.v[2].y);
  t.max_y = t.v[0].y > t.v[1].y ? (t.v[0].y > t.v[2].y ? t.v[0].y : t.v[2].y)
                                : (t.v[1].y > t.v[2].y ? t.v[1].y : t.v[2].y);
  return true;
}

// Coverage of the sample at (px, py); on success e[] holds the barycentric weights times the
// area (e[i] weights v[i]).
REYES_HDI bool triangle_covers(const EdgeTriangle& t, int64_t px, int64_t py, int64_t e[3]) {
  e[0] = edge_function(t.v[1], t.v[2], px, py);
  e[1] = edge_function(t.v[2], t.v[0], px, py);
  e[2] = edge_function(t.v[0], t.v[1], px, py);
  return e[0] - t.bias[0] >= 0 && e[1] - t.bias[1] >= 0 && e[2] - t.bias[2] >= 0;
}

// v[i] of three by selection, not by address: an index known only at run time (the winding)
// would put a device caller's array in local memory.
template <typename V>
REYES_HDI V pick_of_three(const V v[3], int i) {
  return i == 0 ? v[0] : i == 1 ? v[1] : v[2];
}

// Interpolates a per-vertex scalar (inputs in the caller's original vertex order).
template <typename T>
REYES_HDI T interpolate(const EdgeTriangle& t, const int64_t e[3], const T value[3]) {
  return (mul_rn(T(e[0]), pick_of_three(value, t.order[0])) +
          mul_rn(T(e[1]), pick_of_three(value, t.order[1])) +
          mul_rn(T(e[2]), pick_of_three(value, t.order[2]))) /
         T(t.area);
}

}  // namespace reyes
