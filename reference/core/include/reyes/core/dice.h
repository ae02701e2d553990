// Dice: grid vertices of a leaf patch, and the raster form of a vertex used by Sample. Shared
// by both renderers so grids agree vertex for vertex.
#pragma once

#include "reyes/core/bezier.h"
#include "reyes/core/camera.h"
#include "reyes/core/crack_free.h"
#include "reyes/core/fixed_point.h"
#include "reyes/core/rasterize.h"

namespace reyes {

template <typename T>
struct DicedVertex {
  Vec3<T> P, N;  // N: the surface's analytic normal (before displacement), oriented
  float u, v;    // parameters in the primitive's [0,1]^2
  T moved;       // camera-space displacement along N (0 when not displaced)
};

// The vertex at the leaf's own parameters (s, t) in [0,1]^2 of the leaf [u0,u1]x[v0,v1] whose
// control points are `leaf`, displaced by `disp` when active.
template <typename T>
REYES_HD DicedVertex<T> dice_vertex_at(const BezierPatch<T>& leaf, float u0, float u1, float v0,
                                       float v1, T s, T t, bool flip,
                                       const DisplacementRef& disp = {}) {
  PatchSample<T> ps = evaluate_patch(leaf, s, t);
  Vec3<T> N = patch_normal(leaf, ps, s, t);
  DicedVertex<T> out;
  out.N = flip ? -N : N;
  out.u = u0 + float(s) * (u1 - u0);
  out.v = v0 + float(t) * (v1 - v0);
  out.moved = T(0);
  out.P = disp.active() ? displace_along(disp, ps.P, out.N, displacement_amount(disp, out.u, out.v),
                                         out.moved)
                        : ps.P;
  return out;
}

// Vertex (i, j) of an nu x nv grid over the leaf, each leaf on its own.
template <typename T>
REYES_HD DicedVertex<T> dice_vertex(const BezierPatch<T>& leaf, float u0, float u1, float v0,
                                    float v1, int nu, int nv, int i, int j, bool flip,
                                    const DisplacementRef& disp = {}) {
  return dice_vertex_at(leaf, u0, u1, v0, v1, T(i) / T(nu), T(j) / T(nv), flip, disp);
}

// Whether crack-free vertex (i, j) is on the leaf's boundary, and if so the edge that places
// it and its index of n along that edge.
template <typename T, int K>
REYES_HDI bool crack_free_boundary_vertex(const PatchItem<T, K>& item, int nu, int nv, int i, int j,
                                          LeafEdgeSpan& span, int& index, int& n) {
  int edge;
  if (!boundary_vertex_edge(item.u0, item.u1, item.v0, item.v1, item.edge_level, nu, nv, i, j, edge,
                            index, n))
    return false;
  span = leaf_edge_span(item.u0, item.u1, item.v0, item.v1, item.edge_level, edge);
  return true;
}

// Vertex (i, j) of a crack-free grid (reyes/core/crack_free.h): inside, as dice_vertex; on the
// boundary, the edge's vertex evaluated (and displaced) from the primitive's patch `root`, with
// the leaf's normal and parameters at that vertex.
template <typename T, int K>
REYES_HD DicedVertex<T> dice_vertex_crack_free(const BezierPatch<T>& root,
                                               const PatchItem<T, K>& item, int nu, int nv, int i,
                                               int j, bool flip, const DisplacementRef& disp = {}) {
  LeafEdgeSpan span;
  int index, n;
  if (!crack_free_boundary_vertex(item, nu, nv, i, j, span, index, n))
    return dice_vertex(item.keys[0], item.u0, item.u1, item.v0, item.v1, nu, nv, i, j, flip, disp);
  T along, moved;
  const Vec3<T> P = leaf_edge_vertex(root, disp, flip, span, n, index, along, moved);
  const T across_u = T(i == 0 ? 0 : 1), across_v = T(j == 0 ? 0 : 1);
  DicedVertex<T> out =
      dice_vertex_at(item.keys[0], item.u0, item.u1, item.v0, item.v1,
                     span.along_u ? along : across_u, span.along_u ? across_v : along, flip);
  out.P = P;
  out.moved = moved;
  return out;
}

// Position of vertex (i, j) of the grid on a later motion key's control points (the same
// parameters as dice_vertex, so the vertex moves, it does not slide over the surface).
template <typename T, int K>
REYES_HD Vec3<T> dice_key_position(const PatchItem<T, K>& item, int key, int nu, int nv, int i,
                                   int j, bool flip = false, const DisplacementRef& disp = {}) {
  const T s = T(i) / T(nu), t = T(j) / T(nv);
  const Vec3<T> P = patch_position(item.keys[key], s, t);
  if (!disp.active()) return P;
  T moved;
  return displaced_patch_point(disp, item.keys[key], P, s, t,
                               item.u0 + float(s) * (item.u1 - item.u0),
                               item.v0 + float(t) * (item.v1 - item.v0), flip, moved);
}

// Position of crack-free vertex (i, j) on motion key `key` (`root`: the primitive at that key),
// displaced by the same amount along that key's normal.
template <typename T, int K>
REYES_HD Vec3<T> dice_key_position_crack_free(const BezierPatch<T>& root,
                                              const PatchItem<T, K>& item, int key, int nu, int nv,
                                              int i, int j, bool flip = false,
                                              const DisplacementRef& disp = {}) {
  LeafEdgeSpan span;
  int index, n;
  if (!crack_free_boundary_vertex(item, nu, nv, i, j, span, index, n))
    return dice_key_position(item, key, nu, nv, i, j, flip, disp);
  T along, moved;
  return leaf_edge_vertex(root, disp, flip, span, n, index, along, moved);
}

template <typename T>
REYES_HDI RasterVertex<T> make_raster_vertex(const CameraT<T>& camera, const Vec3<T>& P) {
  RasterVertex<T> rv;
  Vec3<T> r = project_to_raster(camera, P);
  rv.z = r.z;
  rv.valid = r.z > T(0) && snap_to_fixed(r.x, r.y, rv.p);
  if (!rv.valid) rv.p.x = rv.p.y = 0;
  return rv;
}

// Does any triangle of micropolygon `corner` face the camera? (Sides 1 backface test, with
// exactly the rasterizer's orientation convention.)
template <typename T>
REYES_HDI bool micropolygon_front_facing(const RasterVertex<T> corner[4], bool flip) {
  int64_t a0 = edge_function(corner[0].p, corner[1].p, corner[2].p.x, corner[2].p.y);
  int64_t a1 = edge_function(corner[0].p, corner[2].p, corner[3].p.x, corner[3].p.y);
  if (flip) {
    a0 = -a0;
    a1 = -a1;
  }
  return a0 > 0 || a1 > 0;
}

}  // namespace reyes
