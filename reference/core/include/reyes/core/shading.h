// Built-in RenderMan surfaces and lights, evaluated at grid vertices. Plain-old-data
// parameters so the same code shades on the host and on the device.
#pragma once

#include <cmath>
#include <cstdint>

#include "reyes/core/hash.h"
#include "reyes/core/vec.h"

namespace reyes {

enum class SurfaceType : int32_t {
  kConstant = 0,
  kMatte = 1,
  kPlastic = 2,
  kMetal = 3,
  kShowNormal = 4,        // debug: N mapped to [0,1]^3
  kShowUV = 5,            // debug: (u, v, 0) of the primitive's parameter space
  kShowGrid = 6,          // debug: a flat colour per grid (hash of the grid id)
  kShowMicropolygon = 7,  // debug: a colour per micropolygon (hash of its id)
  kDefault = 8,  // RenderMan's defaultsurface: Cs * (0.2 + 0.8 * facing ratio), needs no light
  kShowST = 9,   // debug: (s, t, 0): the st primitive variable, or (u, v) without one
};

struct Material {
  SurfaceType surface = SurfaceType::kDefault;
  float Cs[3] = {1, 1, 1};
  float Os[3] = {1, 1, 1};
  float Ka = 1, Kd = 1, Ks = 0.5f, roughness = 0.1f;
  float specularcolor[3] = {1, 1, 1};
};

enum class LightType : int32_t { kAmbient = 0, kDistant = 1, kPoint = 2 };

// Camera-space light; `color` already holds intensity * lightcolor.
struct Light {
  LightType type = LightType::kAmbient;
  float color[3] = {1, 1, 1};
  float position[3] = {0, 0, 0};   // point lights
  float direction[3] = {0, 0, 1};  // distant lights: the direction light travels (to - from)
};

template <typename T>
REYES_HDI Vec3<T> vec3_of(const float a[3]) {
  return Vec3<T>(T(a[0]), T(a[1]), T(a[2]));
}

template <typename T>
REYES_HDI Vec3<T> hash_color(uint32_t id) {
  uint32_t h = hash_u32(id ^ 0x9e3779b9u);
  return Vec3<T>(T(0.25) + T(0.75) * T((h >> 0) & 255u) / T(255),
                 T(0.25) + T(0.75) * T((h >> 8) & 255u) / T(255),
                 T(0.25) + T(0.75) * T((h >> 16) & 255u) / T(255));
}

struct ShadingPoint {
  float u, v;          // primitive parameters
  float s, t;          // texture coordinates: (u, v) unless the primitive has an st variable
  uint32_t grid_id;    // for the debug surfaces
  uint32_t vertex_id;  // for the debug surfaces
};

// The shading point of grid vertex `vertex_id` at leaf parameters (u, v) of a primitive that
// covers [u_range[0], u_range[1]] x [v_range[0], v_range[1]] of the patch it came from.
REYES_HDI ShadingPoint make_shading_point(const float u_range[2], const float v_range[2], float u,
                                          float v, uint32_t grid_id, uint32_t vertex_id) {
  ShadingPoint sp;
  sp.u = u_range[0] + u * (u_range[1] - u_range[0]);
  sp.v = v_range[0] + v * (v_range[1] - v_range[0]);
  sp.s = sp.u;
  sp.t = sp.v;
  sp.grid_id = grid_id;
  sp.vertex_id = vertex_id;
  return sp;
}

// Shades one vertex. P and N in camera space (eye at the origin); N need not be normalized.
// Returns Ci (premultiplied by Oi, which is 1: only opaque surfaces are supported). Called,
// never inlined, on the device, so both GPU schedules shade with the same roundings.
template <typename T>
REYES_HD_CALLED Vec3<T> shade_vertex(const Material& m, const Light* lights, int light_count,
                                     Vec3<T> P, Vec3<T> N, const ShadingPoint& sp) {
  const Vec3<T> up(T(0), T(0), T(-1));
  Vec3<T> Nn = normalize_or(N, up);
  Vec3<T> V = normalize_or(-P, up);           // towards the eye
  Vec3<T> Nf = dot(Nn, V) < T(0) ? -Nn : Nn;  // faceforward
  Vec3<T> Cs = vec3_of<T>(m.Cs), Os = vec3_of<T>(m.Os);
  switch (m.surface) {
    case SurfaceType::kShowNormal:
      return Vec3<T>(Nn.x * T(0.5) + T(0.5), Nn.y * T(0.5) + T(0.5), Nn.z * T(0.5) + T(0.5));
    case SurfaceType::kShowUV:
      return Vec3<T>(T(sp.u), T(sp.v), T(0));
    case SurfaceType::kShowST:
      return Vec3<T>(T(sp.s), T(sp.t), T(0));
    case SurfaceType::kShowGrid:
      return hash_color<T>(sp.grid_id);
    case SurfaceType::kShowMicropolygon:
      return hash_color<T>(sp.grid_id * 2654435761u + sp.vertex_id);
    case SurfaceType::kConstant:
      return Cs * Os;
    case SurfaceType::kDefault:
      return Cs * Os * (T(0.2) + T(0.8) * dot(Nf, V));
    default:
      break;
  }
  Vec3<T> ambient, diffuse, specular;
  T inv_roughness = T(1) / (m.roughness > T(1e-4) ? T(m.roughness) : T(1e-4));
  for (int i = 0; i < light_count; ++i) {
    const Light& l = lights[i];
    Vec3<T> Cl = vec3_of<T>(l.color);
    if (l.type == LightType::kAmbient) {
      ambient += Cl;
      continue;
    }
    Vec3<T> L;  // towards the light
    if (l.type == LightType::kDistant) {
      L = normalize_or(-vec3_of<T>(l.direction), up);
    } else {
      Vec3<T> d = vec3_of<T>(l.position) - P;
      T d2 = dot(d, d);
      L = normalize_or(d, up);
      Cl = Cl * (d2 > T(0) ? T(1) / d2 : T(0));
    }
    T ndotl = dot(Nf, L);
    if (ndotl <= T(0)) continue;
    diffuse += Cl * ndotl;
    Vec3<T> H = normalize_or(L + V, Nf);
    T ndoth = dot(Nf, H);
    if (ndoth > T(0)) specular += Cl * T(std::pow(ndoth, inv_roughness));
  }
  Vec3<T> spec_color = vec3_of<T>(m.specularcolor);
  Vec3<T> Ci;
  switch (m.surface) {
    case SurfaceType::kMatte:
      Ci = Cs * (ambient * T(m.Ka) + diffuse * T(m.Kd));
      break;
    case SurfaceType::kMetal:
      Ci = Cs * (ambient * T(m.Ka) + specular * T(m.Ks));
      break;
    default:  // plastic
      Ci = Cs * (ambient * T(m.Ka) + diffuse * T(m.Kd)) + spec_color * specular * T(m.Ks);
      break;
  }
  return Ci * Os;
}

}  // namespace reyes
