// Displacement in Dice (docs/displacement.md), written once for both renderers: the built-in
// displacement shaders, the displaced position of a grid vertex, and the shading normal
// recomputed from the displaced grid. Only +, -, *, /, floor and sqrt, so host and device
// compute the same bits in the verification build.
#pragma once

#include <cmath>
#include <cstdint>

#include "reyes/core/bezier.h"
#include "reyes/core/vec.h"

namespace reyes {

enum class DisplacementType : int32_t {
  kNone = 0,
  kBumps = 1,      // "bumps": amplitude * bump(frequency * s) * bump(frequency * t)
  kHeightMap = 2,  // "heightmap": Km * bilinear lookup of a one-channel OpenEXR map at (s, t)
};

// One primitive's displacement: plain data, uploaded as is to the device.
struct Displacement {
  DisplacementType type = DisplacementType::kNone;
  float amplitude = 0, frequency = 1;  // bumps
  float Km = 1;                        // heightmap: height scale
  uint32_t map_offset = 0;             // heightmap: first texel in the frame's texel array
  int32_t map_width = 0, map_height = 0;
  float to_camera = 1;  // shader-space length -> camera-space length (the transform's scale)
  float bound = 0;      // displacementbound, camera space: how far a point may move
  float s_range[2] = {0, 1}, t_range[2] = {0, 1};  // the primitive's (s, t) = its u_range, v_range
};

// What a dicer needs to displace: the primitive's shader (null: not displaced) and the frame's
// texels (every height map, concatenated).
struct DisplacementRef {
  const Displacement* shader = nullptr;
  const float* texels = nullptr;
  REYES_HDI bool active() const { return shader != nullptr; }
};

// The smooth periodic bump profile: 16 f^2 (1 - f)^2 of the fraction f of x, 0 with zero slope
// at every integer, 1 halfway. A polynomial stand-in for sin^2(pi x) that rounds alike on
// every device (sin does not).
REYES_HDI float bump_profile(float x) {
  const float f = x - std::floor(x);
  const float g = f * (1.0f - f);
  return 16.0f * g * g;
}

// The map's value at (s, t): texel centres at ((i + 0.5) / width, (j + 0.5) / height), row 0 at
// t = 0, clamped at the borders, bilinear between the four nearest texels.
REYES_HD inline float height_map_lookup(const float* texels, int width, int height, float s,
                                        float t) {
  const float x = s * float(width) - 0.5f, y = t * float(height) - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float ax = x - fx0, ay = y - fy0;
  int x0 = int(fx0), y0 = int(fy0);
  int x1 = x0 + 1, y1 = y0 + 1;
  x0 = x0 < 0 ? 0 : (x0 >= width ? width - 1 : x0);
  x1 = x1 < 0 ? 0 : (x1 >= width ? width - 1 : x1);
  y0 = y0 < 0 ? 0 : (y0 >= height ? height - 1 : y0);
  y1 = y1 < 0 ? 0 : (y1 >= height ? height - 1 : y1);
  const float a = load_readonly(texels + size_t(y0) * size_t(width) + size_t(x0));
  const float b = load_readonly(texels + size_t(y0) * size_t(width) + size_t(x1));
  const float c = load_readonly(texels + size_t(y1) * size_t(width) + size_t(x0));
  const float d = load_readonly(texels + size_t(y1) * size_t(width) + size_t(x1));
  const float top = a + (b - a) * ax, bottom = c + (d - c) * ax;
  return top + (bottom - top) * ay;
}

// The shader's displacement at primitive parameters (u, v), in shader-space units along the
// normal. (s, t) is computed exactly as the shading point's (make_shading_point).
REYES_HD inline float displacement_amount(const DisplacementRef& ref, float u, float v) {
  const Displacement& d = *ref.shader;
  const float s = d.s_range[0] + u * (d.s_range[1] - d.s_range[0]);
  const float t = d.t_range[0] + v * (d.t_range[1] - d.t_range[0]);
  switch (d.type) {
    case DisplacementType::kBumps:
      return d.amplitude * bump_profile(d.frequency * s) * bump_profile(d.frequency * t);
    case DisplacementType::kHeightMap:
      return d.Km * height_map_lookup(ref.texels + d.map_offset, d.map_width, d.map_height, s, t);
    default:
      return 0.0f;
  }
}

// P moved `amount` shader units along the unit normal N (oriented: the normal the surface
// shades with). A vanishing normal leaves P where it is. `moved` gets the camera-space distance.
template <typename T>
REYES_HD Vec3<T> displace_along(const DisplacementRef& ref, const Vec3<T>& P, const Vec3<T>& N,
                                float amount, T& moved) {
  const T len2 = dot(N, N);
  moved = T(amount) * T(ref.shader->to_camera);
  if (!(len2 > T(0)) || moved == T(0)) return P;
  return P + N * (moved / std::sqrt(len2));
}

// The displaced point of `patch` at its parameters (s, t), a point whose primitive parameters
// are (u, v), with the patch's own normal there (negated when `flip`).
template <typename T>
REYES_HD Vec3<T> displaced_patch_point(const DisplacementRef& ref, const BezierPatch<T>& patch,
                                       const Vec3<T>& P, T s, T t, float u, float v, bool flip,
                                       T& moved) {
  const PatchSample<T> ps = evaluate_patch(patch, s, t);
  Vec3<T> N = patch_normal(patch, ps, s, t);
  if (flip) N = -N;
  return displace_along(ref, P, N, displacement_amount(ref, u, v), moved);
}

// Whether a displacement of camera-space length `moved` leaves the bound its patch was culled
// and split with (production renderers warn on it: the image can miss what moved out).
REYES_HDI bool outside_displacement_bound(const DisplacementRef& ref, float moved) {
  const float m = moved < 0.0f ? -moved : moved;
  return m > ref.shader->bound * 1.0001f;
}

// The shading normal of displaced grid vertex (i, j) of an nu x nv grid, from its neighbours'
// positions (central differences inside, one-sided on the border; `P(i, j)` loads a vertex),
// oriented like the surface (negated when `flip`). Where the differences vanish (a collapsed
// edge, zero-length crack-free boundary segments) it keeps `fallback`.
template <typename T, typename LoadP>
REYES_HD Vec3<T> displaced_grid_normal(const LoadP& P, int nu, int nv, int i, int j, bool flip,
                                       const Vec3<T>& fallback) {
  const int i0 = i > 0 ? i - 1 : i, i1 = i < nu ? i + 1 : i;
  const int j0 = j > 0 ? j - 1 : j, j1 = j < nv ? j + 1 : j;
  const Vec3<T> du = P(i1, j) - P(i0, j), dv = P(i, j1) - P(i, j0);
  Vec3<T> n = cross(du, dv);
  if (flip) n = -n;
  const T scale = dot(du, du) * dot(dv, dv);
  return dot(n, n) > scale * T(1e-12) && dot(n, n) > T(0) ? n : fallback;
}

}  // namespace reyes
