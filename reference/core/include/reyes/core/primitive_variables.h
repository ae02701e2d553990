// RenderMan primitive variables that reach the shader: a colour (Cs), a shading normal (N) and
// texture coordinates (st) given per vertex, per face corner or per face of a primitive. The
// scene reader turns each into a bicubic Bezier "patch" of values over the primitive's own
// parameters [0,1]^2 (bilinear data degree-elevated exactly, vertex data of a subdivision mesh
// by the mesh's own limit surface), so Shade evaluates it like a position: at the grid vertex's
// (u, v), with the same Bezier evaluation on both backends. A primitive without variables
// carries none and pays nothing.
#pragma once

#include <cstdint>

#include "reyes/core/bezier.h"
#include "reyes/core/shading.h"

namespace reyes {

enum VariableMask : uint32_t {
  kVariableCs = 1u,
  kVariableN = 2u,   // camera space, at shutter open; replaced by the displaced surface's normal
  kVariableSt = 4u,  // (s, t, 0)
};

template <typename T>
struct PrimitiveVariables {
  uint32_t mask = 0;
  BezierPatch<T> Cs, N, st;
};

template <typename T, typename U>
PrimitiveVariables<T> convert_variables(const PrimitiveVariables<U>& in) {
  PrimitiveVariables<T> out;
  out.mask = in.mask;
  out.Cs = convert_patch<T>(in.Cs);
  out.N = convert_patch<T>(in.N);
  out.st = convert_patch<T>(in.st);
  return out;
}

// What Shade gets at one grid vertex: the primitive's material with the vertex's Cs, the
// shading normal and the shading point's (s, t). `u`, `v`: the vertex's parameters in the
// primitive's [0,1]^2. `displaced`: the primitive's normal comes from its displaced surface, so
// an N variable does not apply. Called, never inlined, on the device (as shade_vertex), so both
// GPU schedules evaluate the variables with the same roundings.
template <typename T>
REYES_HD_CALLED void apply_variables(const PrimitiveVariables<T>& vars, float u, float v,
                                     bool displaced, Material& m, Vec3<T>& N, ShadingPoint& sp) {
  const T tu = T(u), tv = T(v);
  if (vars.mask & kVariableCs) {
    const Vec3<T> Cs = patch_position(vars.Cs, tu, tv);
    m.Cs[0] = float(Cs.x), m.Cs[1] = float(Cs.y), m.Cs[2] = float(Cs.z);
  }
  if ((vars.mask & kVariableN) && !displaced) N = patch_position(vars.N, tu, tv);
  if (vars.mask & kVariableSt) {
    const Vec3<T> st = patch_position(vars.st, tu, tv);
    sp.s = float(st.x), sp.t = float(st.y);
  }
}

// Shade for one grid vertex, as both backends do it: its shading point, its primitive's
// variables when it has any (`vars` null: none, the material as it is), then shade_vertex.
// `u`, `v`: the vertex's parameters in the primitive's [0,1]^2.
template <typename T>
REYES_HDI Vec3<T> shade_grid_vertex(const Material& m, const PrimitiveVariables<T>* vars,
                                    bool displaced, const Light* lights, int light_count,
                                    const Vec3<T>& P, Vec3<T> N, const float u_range[2],
                                    const float v_range[2], float u, float v, uint32_t grid_id,
                                    uint32_t vertex_id) {
  ShadingPoint sp = make_shading_point(u_range, v_range, u, v, grid_id, vertex_id);
  if (!vars) return shade_vertex<T>(m, lights, light_count, P, N, sp);
  Material with_vars = m;
  apply_variables(*vars, u, v, displaced, with_vars, N, sp);
  return shade_vertex<T>(with_vars, lights, light_count, P, N, sp);
}

}  // namespace reyes
