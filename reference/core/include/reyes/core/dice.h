// Dice: grid vertices of a leaf patch, and the raster form of a vertex used by Sample. Shared
// by both renderers so grids agree vertex for vertex.
#pragma once

#include "reyes/core/bezier.h"
#include "reyes/core/camera.h"
#include "reyes/core/fixed_point.h"
#include "reyes/core/rasterize.h"

namespace reyes {

template <typename T>
struct DicedVertex {
  Vec3<T> P, N;
  float u, v;  // parameters in the primitive's [0,1]^2
};

// Vertex (i, j) of an nu x nv grid over the leaf [u0,u1]x[v0,v1] whose control points are `leaf`.
template <typename T>
REYES_HD DicedVertex<T> dice_vertex(const BezierPatch<T>& leaf, float u0, float u1, float v0,
                                    float v1, int nu, int nv, int i, int j, bool flip) {
  T s = T(i) / T(nu), t = T(j) / T(nv);
  PatchSample<T> ps = evaluate_patch(leaf, s, t);
  Vec3<T> N = patch_normal(leaf, ps, s, t);
  DicedVertex<T> out;
  out.P = ps.P;
  out.N = flip ? -N : N;
  out.u = u0 + float(s) * (u1 - u0);
  out.v = v0 + float(t) * (v1 - v0);
  return out;
}

// Position of vertex (i, j) of the grid on a later motion key's control points (the same
// parameters as dice_vertex, so the vertex moves, it does not slide over the surface).
template <typename T>
REYES_HDI Vec3<T> dice_key_position(const BezierPatch<T>& key, int nu, int nv, int i, int j) {
  return patch_position(key, T(i) / T(nu), T(j) / T(nv));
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
