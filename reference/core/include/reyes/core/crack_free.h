// Crack-free dicing (docs/crack-free-dicing.md), written once for both renderers. Two grids
// that meet along an edge agree on it vertex for vertex:
// - Every leaf edge has a level: its number of segments is 2^level, decided by the edge alone.
//   A primitive's boundary gets its level from its own four control points (so two primitives
//   whose boundary control points coincide decide alike), a split seam from the seam's control
//   points when it is made. A split across an edge halves it: each child's part has one level
//   less, so the vertices of both halves are exactly the vertices of the whole edge.
// - Below level 0 an edge is a piece of one straight segment of the neighbour's edge: its
//   vertices lie on that segment's chord.
// - Edge vertices are evaluated from the primitive's own patch at their (dyadic, so exact)
//   parameters, with the boundary curves in a canonical direction, never from the leaf's
//   subdivided control points: both sides compute the same numbers.
// - The grid's rate along an edge is at least the edge's segment count; boundary vertex i
//   snaps to the nearest edge vertex, so a grid finer than its edge has zero-length boundary
//   segments (degenerate triangles the rasterizer skips) and no T-junction.
#pragma once

#include <cmath>
#include <cstdint>

#include "reyes/core/bezier.h"
#include "reyes/core/camera.h"
#include "reyes/core/displacement.h"
#include "reyes/core/records.h"
#include "reyes/core/split_decision.h"

namespace reyes {

// At most 2^14 segments per edge.
constexpr int kMaxEdgeLevel = 14;
// A seam that crosses the eye plane has no projected length: it gets this level (256 segments),
// halved by every later split across it.
constexpr int kUnprojectableEdgeLevel = 8;
// Levels only go down by splits; past this the edge is a speck of one segment anyway.
constexpr int kMinEdgeLevel = -100;

// The leaf's edges, counter-clockwise in (u, v): v = v0, u = u1, v = v1, u = u0.
enum LeafEdge : int { kEdgeBottom = 0, kEdgeRight = 1, kEdgeTop = 2, kEdgeLeft = 3 };

REYES_HDI bool edge_runs_along_u(int edge) {
  return edge == kEdgeBottom || edge == kEdgeTop;
}

// The four control points of one boundary curve of a patch, in increasing u or v.
template <typename T>
REYES_HDI void boundary_curve(const BezierPatch<T>& p, int edge, Vec3<T> c[4]) {
  for (int i = 0; i < 4; ++i)
    c[i] = edge == kEdgeBottom ? p.at(0, i)
           : edge == kEdgeTop  ? p.at(3, i)
           : edge == kEdgeLeft ? p.at(i, 0)
                               : p.at(i, 3);
}

template <typename T>
REYES_HDI bool lexicographic_less(const Vec3<T>& a, const Vec3<T>& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

// Whether a curve runs against its canonical direction (the one that starts at the
// lexicographically smaller end): two patches sharing a boundary in opposite directions both
// evaluate it in the canonical one.
template <typename T>
REYES_HDI bool curve_reversed(const Vec3<T> c[4]) {
  if (lexicographic_less(c[3], c[0])) return true;
  if (lexicographic_less(c[0], c[3])) return false;
  return lexicographic_less(c[2], c[1]);  // closed curve: by its inner points
}

// The level of an edge curve given at K motion keys (points key-major, 4 per key): the
// projected control-polygon length, largest over the keys, in micropolygon sides, rounded up
// to a power of two.
template <int K, typename T>
REYES_HD int edge_level_of_curve(const Vec3<T>* curves, const SplitParams<T>& params) {
  const CameraT<T>& cam = params.camera;
  T longest = T(0);
  for (int k = 0; k < K; ++k) {
    const Vec3<T>* c = curves + 4 * k;
    const bool rev = curve_reversed(c);
    Vec3<T> r[4];
    for (int i = 0; i < 4; ++i) {
      const Vec3<T>& p = c[rev ? 3 - i : i];
      if (cam.projection == Projection::kPerspective && !(p.z >= cam.near_clip))
        return kUnprojectableEdgeLevel;
      r[i] = project_to_raster(cam, p);
    }
    T len = T(0);
    for (int i = 0; i < 3; ++i) len += planar_distance(r[i], r[i + 1]);
    longest = len > longest ? len : longest;
  }
  const T segments = longest / params.micropolygon_side;
  if (!(segments <= T(1 << kMaxEdgeLevel))) return kMaxEdgeLevel;  // also NaN
  int level = 0;
  while (T(1 << level) < segments) ++level;
  return level;
}

// The levels of a primitive's root item, from its boundary curves.
template <int K, typename T>
REYES_HD void set_root_edge_levels(PatchItem<T, K>& item, const SplitParams<T>& params) {
  for (int e = 0; e < 4; ++e) {
    Vec3<T> c[4 * K];
    for (int k = 0; k < K; ++k) boundary_curve(item.keys[k], e, c + 4 * k);
    item.edge_level[e] = int8_t(edge_level_of_curve<K>(c, params));
  }
}

// Child `which` (0 lower, 1 upper) of a split in u or v: the two edges the split crosses lose
// a level, the seam gets `seam_level`, the edge it does not touch keeps the parent's.
template <typename T, int K>
REYES_HDI void set_child_edge_levels(const PatchItem<T, K>& parent, bool split_in_u, int which,
                                     int seam_level, PatchItem<T, K>& child) {
  for (int e = 0; e < 4; ++e) child.edge_level[e] = parent.edge_level[e];
  const int crossed[2] = {split_in_u ? kEdgeBottom : kEdgeLeft, split_in_u ? kEdgeTop : kEdgeRight};
  for (int c : crossed) {
    const int l = parent.edge_level[c] - 1;
    child.edge_level[c] = int8_t(l < kMinEdgeLevel ? kMinEdgeLevel : l);
  }
  const int seam =
      split_in_u ? (which == 0 ? kEdgeRight : kEdgeLeft) : (which == 0 ? kEdgeTop : kEdgeBottom);
  child.edge_level[seam] = int8_t(seam_level);
}

// The primitive boundary that a line of constant parameter `fixed` (0 or 1) running along u or
// v is.
REYES_HDI int primitive_boundary_edge(bool along_u, float fixed) {
  return along_u ? (fixed == 0.0f ? kEdgeBottom : kEdgeTop)
                 : (fixed == 0.0f ? kEdgeLeft : kEdgeRight);
}

// The curve a split makes (4 points per key: the lower child's right or top boundary, bit for
// bit the upper child's left or bottom one), into `seam` at key `k`.
template <typename T>
REYES_HDI void seam_curve(const BezierPatch<T>& lo_key, bool split_in_u, int k, Vec3<T>* seam) {
  boundary_curve(lo_key, split_in_u ? kEdgeRight : kEdgeTop, seam + 4 * k);
}

// A point of the primitive's patch on a boundary or seam, at global parameters (u, v) that
// both neighbours compute exactly: on a primitive boundary, the boundary curve in its
// canonical direction; inside, the patch.
template <typename T>
REYES_HD Vec3<T> surface_line_point(const BezierPatch<T>& root, float u, float v) {
  const bool on_v = v == 0.0f || v == 1.0f, on_u = u == 0.0f || u == 1.0f;
  if (!on_v && !on_u) return patch_position(root, T(u), T(v));
  Vec3<T> c[4];
  boundary_curve(root, on_v ? primitive_boundary_edge(true, v) : primitive_boundary_edge(false, u),
                 c);
  T t = T(on_v ? u : v);
  if (curve_reversed(c)) {
    Vec3<T> tmp = c[0];
    c[0] = c[3], c[3] = tmp;
    tmp = c[1];
    c[1] = c[2], c[2] = tmp;
    t = T(1) - t;  // exact: t is dyadic
  }
  T w[4];
  bernstein3(t, w);
  return weighted4(c[0], c[1], c[2], c[3], w);
}

// A leaf edge for dicing: its global parameter range along it, the other parameter, its level.
struct LeafEdgeSpan {
  bool along_u;
  float a0, a1;  // along the edge
  float fixed;   // the other parameter
  int level;
};

REYES_HDI LeafEdgeSpan leaf_edge_span(float u0, float u1, float v0, float v1,
                                      const int8_t levels[4], int edge) {
  LeafEdgeSpan s;
  s.along_u = edge_runs_along_u(edge);
  s.a0 = s.along_u ? u0 : v0;
  s.a1 = s.along_u ? u1 : v1;
  s.fixed = edge == kEdgeBottom ? v0 : edge == kEdgeTop ? v1 : edge == kEdgeLeft ? u0 : u1;
  s.level = levels[edge];
  return s;
}

// The straight segment of the neighbour's edge that a sub-segment edge (level < 0) lies on:
// its global parameter range [s0, s1] (dyadic: a power-of-two multiple of the leaf's range).
REYES_HDI void chord_of(const LeafEdgeSpan& e, float& s0, float& s1) {
  float seg = e.a1 - e.a0;
  for (int l = e.level; l < 0 && seg < 1.0f; ++l) seg *= 2.0f;  // exact
  s0 = std::floor(e.a0 / seg) * seg;
  s1 = s0 + seg;
}

// Whether parameter `a` of this edge lies strictly inside a chord (so a vertex there is on the
// chord, not on the surface).
REYES_HDI bool inside_chord(const LeafEdgeSpan& e, float a) {
  if (e.level >= 0) return false;
  float s0, s1;
  chord_of(e, s0, s1);
  return a != s0 && a != s1;
}

// surface_line_point, displaced along the primitive's own normal at (u, v) (negated when
// `flip`): both neighbours on a split seam evaluate the same patch at the same parameters.
// `moved` gets the camera-space displacement.
template <typename T>
REYES_HD Vec3<T> displaced_line_point(const BezierPatch<T>& root, const DisplacementRef& disp,
                                      bool flip, float u, float v, T& moved) {
  const Vec3<T> P = surface_line_point(root, u, v);
  moved = T(0);
  if (!disp.active()) return P;
  return displaced_patch_point(disp, root, P, T(u), T(v), u, v, flip, moved);
}

template <typename T>
REYES_HDI Vec3<T> edge_point(const BezierPatch<T>& root, const DisplacementRef& disp, bool flip,
                             const LeafEdgeSpan& e, float a, T& moved) {
  return e.along_u ? displaced_line_point(root, disp, flip, a, e.fixed, moved)
                   : displaced_line_point(root, disp, flip, e.fixed, a, moved);
}

// Vertex i (0..n) of a grid edge of n micropolygons (n >= the edge's segments), displaced by
// `disp` when active. `s_local` gets the vertex's parameter along the edge in the leaf's
// [0, 1] (for its normal), `moved` its camera-space displacement (on a chord: the larger of
// its ends').
template <typename T>
REYES_HD Vec3<T> leaf_edge_vertex(const BezierPatch<T>& root, const DisplacementRef& disp,
                                  bool flip, const LeafEdgeSpan& e, int n, int i, T& s_local,
                                  T& moved) {
  if (e.level >= 0) {
    const int64_t segs = int64_t(1) << e.level;
    const int64_t k = (int64_t(2) * i * segs + n) / (int64_t(2) * n);  // nearest edge vertex
    const float f = float(k) / float(segs);
    s_local = T(f);
    const float a = k == segs ? e.a1 : e.a0 + (e.a1 - e.a0) * f;  // exact: dyadic
    return edge_point(root, disp, flip, e, a, moved);
  }
  const float f = float(i) / float(n);
  s_local = T(f);
  const float a = i == n ? e.a1 : e.a0 + (e.a1 - e.a0) * f;
  float s0, s1;
  chord_of(e, s0, s1);
  if (a == s0 || a == s1) return edge_point(root, disp, flip, e, a, moved);
  T moved_a, moved_b;
  const Vec3<T> A = edge_point(root, disp, flip, e, s0, moved_a),
                B = edge_point(root, disp, flip, e, s1, moved_b);
  moved = std::fabs(moved_a) > std::fabs(moved_b) ? moved_a : moved_b;
  const float seg = s1 - s0;
  // On a primitive boundary run against its canonical direction, interpolate from the other
  // end, as the neighbour that runs along it does.
  bool reversed = false;
  if (e.fixed == 0.0f || e.fixed == 1.0f) {
    Vec3<T> c[4];
    boundary_curve(root, primitive_boundary_edge(e.along_u, e.fixed), c);
    reversed = curve_reversed(c);
  }
  if (reversed) return B + (A - B) * T((s1 - a) / seg);
  return A + (B - A) * T((a - s0) / seg);
}

// Whether grid vertex (i, j) of an nu x nv grid is on the leaf's boundary; if so, `edge` gets
// the edge whose rule places it and `index`/`n` its position along that edge. A corner takes
// the edge on whose chord it lies, if any (at most one can have it inside: two seams' chords
// cannot both contain the point where they meet).
REYES_HDI bool boundary_vertex_edge(float u0, float u1, float v0, float v1, const int8_t levels[4],
                                    int nu, int nv, int i, int j, int& edge, int& index, int& n) {
  int cand[2], count = 0;
  if (j == 0) cand[count++] = kEdgeBottom;
  if (j == nv) cand[count++] = kEdgeTop;
  if (i == 0 && count < 2) cand[count++] = kEdgeLeft;
  if (i == nu && count < 2) cand[count++] = kEdgeRight;
  if (count == 0) return false;
  edge = cand[0];
  if (count == 2) {
    const LeafEdgeSpan e1 = leaf_edge_span(u0, u1, v0, v1, levels, cand[1]);
    const float a1 = e1.along_u ? (i == 0 ? u0 : u1) : (j == 0 ? v0 : v1);
    if (inside_chord(e1, a1)) edge = cand[1];
  }
  const bool along_u = edge_runs_along_u(edge);
  index = along_u ? i : j;
  n = along_u ? nu : nv;
  return true;
}

}  // namespace reyes
