// The shading part of the forward error model (float_error.h; docs/verification.md section 7):
// how far shade_vertex's Ci can move when its inputs P and N are within their bounds and its
// own arithmetic rounds, surface by surface, written beside shade_vertex's structure. Evaluated
// in double at one implementation's values of P and N, with every sensitivity taken over the
// whole interval the inputs may lie in (a monotone term by its values at the interval's ends),
// so the bound holds for any P and N within their bounds, not just to first order.
//
// Where a result is discontinuous in its inputs the bound is not finite: faceforward turns the
// normal when N.V changes sign, so a lit surface seen edge-on within the normal's bound of
// grazing can shade either side. Such a vertex is flagged `grazing` and the caller classifies
// it as ill-conditioned instead of comparing its colour.
#pragma once

#include <cmath>

#include "reyes/core/bezier.h"
#include "reyes/core/float_error.h"
#include "reyes/core/shading.h"
#include "reyes/core/vec.h"

namespace reyes::float_error {

struct ShadingErrorInput {
  const Material* material = nullptr;
  const Light* lights = nullptr;
  int light_count = 0;
  Vec3d P, N;                                      // one implementation's values (N not normalized)
  double position = 0;                             // |P - exact P| (Euclidean)
  double normal = 0;                               // angle between N and the exact normal, radians
  float u_range[2] = {0, 1}, v_range[2] = {0, 1};  // the primitive's (for showuv)
  // Primitive variables (primitive_variables.h): the material holds the vertex's Cs, within
  // Cs_error (per channel, absolute) of the exact one; with an st variable, (s, t) within
  // st_error of theirs (without one, showst shows the parameters, as showuv).
  Vec3d Cs_error;
  bool st_variable = false;
  double st_error[2] = {0, 0};
  double u = kFloatU;
  // powf's error, in ULPs of the result: glibc's is below 1, CUDA's documented maximum 4.
  double pow_ulps = 4;
};

// Bound on |V_c - exact V_c| per coordinate of a primitive variable (primitive_variables.h)
// evaluated at a grid vertex's parameters (s, t) (apply_variables): the patch converted to the
// renderer's scalar and evaluated (kConvertRoundings + kEvaluationRoundings of its largest
// control value), the vertex's parameters off their exact values (the leaf parameter's rounding
// and u0 + s (u1 - u0): 3 roundings of a parameter in [0, 1]) through the variable's
// derivatives, and the result converted to float (Cs, st) or carried as is (N).
inline Vec3d variable_error(const BezierPatch<double>& patch, double s, double t, double u) {
  Vec3d magnitude;
  for (const Vec3d& c : patch.p)
    for (int i = 0; i < 3; ++i) magnitude[i] = std::fmax(magnitude[i], std::fabs(c[i]));
  const PatchSample<double> at = evaluate_patch(patch, s, t);
  Vec3d out;
  for (int i = 0; i < 3; ++i)
    out[i] = gamma(kConvertRoundings + kEvaluationRoundings, u) * magnitude[i] +
             3 * u * (std::fabs(at.dPdu[i]) + std::fabs(at.dPdv[i])) + kFloatU * std::fabs(at.P[i]);
  return out;
}

struct ShadingError {
  Vec3d bound;           // per channel, absolute
  bool grazing = false;  // faceforward may turn the normal: no finite bound
};

namespace detail {

inline double clamp_angle(double a) {
  return a < 3.141592653589793 ? a : 3.141592653589793;
}

// x^p for x > 0, 0 otherwise (the specular lobe, gated by N.H > 0); monotone in x.
inline double lobe(double x, double p) {
  return x > 0 ? std::pow(x, p) : 0.0;
}

// Bounds of the diffuse and specular sums of shade_vertex's light loop.
struct LightSums {
  Vec3d diffuse_error, specular_error;  // absolute
  Vec3d ambient_mag, diffuse_mag, specular_mag;
};

inline LightSums light_sums(const ShadingErrorInput& in, const Vec3d& Nf, const Vec3d& V, double tN,
                            double tV) {
  LightSums s;
  const Material& m = *in.material;
  const double roughness = m.roughness > 1e-4f ? double(m.roughness) : 1e-4;
  const double p = 1.0 / roughness;
  const double pow_rel = 2 * in.pow_ulps * in.u;
  const double lenP = length(in.P);
  for (int i = 0; i < in.light_count; ++i) {
    const Light& l = in.lights[i];
    const Vec3d Cl0(l.color[0], l.color[1], l.color[2]);
    const Vec3d absCl(std::fabs(Cl0.x), std::fabs(Cl0.y), std::fabs(Cl0.z));
    if (l.type == LightType::kAmbient) {
      s.ambient_mag += absCl;
      continue;
    }
    Vec3d L;
    double tL = normalize_angle_error(in.u), scale = 1, scale_rel = 0;
    if (l.type == LightType::kDistant) {
      L = normalize_or(-vec3_of<double>(l.direction), Vec3d(0, 0, -1));
    } else {
      const Vec3d d = vec3_of<double>(l.position) - in.P;
      const double dl = length(d);
      if (!(dl > 0)) continue;
      const double moved =
          in.position + gamma(1, in.u) * (length(vec3_of<double>(l.position)) + lenP);
      if (!(moved < dl)) {
        tL = 3.141592653589793;
      } else {
        tL += moved / dl;
      }
      L = d * (1.0 / dl);
      scale = 1.0 / (dl * dl);
      // 1 / d^2 with d within `moved`: relative (dl / (dl - moved))^2 - 1, and d2's 5 roundings.
      const double r = moved < dl ? dl / (dl - moved) : 1e30;
      scale_rel = r * r - 1 + gamma(5, in.u);
    }
    const Vec3d Cl = absCl * scale;
    const double ndotl = dot(Nf, L);
    const double e_ndl = tN + tL + gamma(3, in.u);
    if (ndotl + e_ndl <= 0) continue;  // unlit for any input within the bounds
    const double lit_hi = ndotl + e_ndl;
    // Diffuse: Cl max(N.L, 0) is 1-Lipschitz in N.L.
    s.diffuse_error += Cl * (e_ndl + scale_rel * lit_hi + gamma(2, in.u) * lit_hi);
    s.diffuse_mag += Cl * (lit_hi * (1 + scale_rel));
    // Specular: the half vector's angle grows as |L + V| shrinks.
    const Vec3d LV = L + V;
    const double h = length(LV);
    const double tH =
        clamp_angle((h > 0 ? (tL + tV) / h : 3.141592653589793) + normalize_angle_error(in.u));
    const Vec3d H = h > 0 ? LV * (1.0 / h) : Nf;
    const double ndoth = dot(Nf, H);
    const double e_ndh = tN + tH + gamma(3, in.u);
    const double hi = std::fmin(1.0, ndoth + e_ndh), lo = ndoth - e_ndh;
    const double f_hi = lobe(hi, p), f_lo = lobe(lo, p);
    // On the terminator (N.L within its bound of 0) the light's specular term may be skipped
    // on one side and not the other: all of it. Else the lobe's range over the interval, powf's
    // error and the rounded exponent 1 / roughness (x^(p(1 + u)) = x^p x^(p u)).
    const bool terminator = ndotl - e_ndl <= 0;
    const double log_term =
        hi > 0 ? p * gamma(1, in.u) * std::fabs(std::log(std::fmax(lo, 1e-30))) : 0;
    const double spec_err = (terminator ? f_hi : f_hi - f_lo) + f_hi * (pow_rel + log_term);
    s.specular_error += Cl * (spec_err + scale_rel * f_hi);
    s.specular_mag += Cl * (f_hi * (1 + scale_rel));
  }
  return s;
}

}  // namespace detail

// The bound of shade_vertex's Ci at one vertex (see the file's comment).
inline ShadingError shading_error(const ShadingErrorInput& in) {
  ShadingError out;
  const Material& m = *in.material;
  const double u = in.u;
  const Vec3d up(0, 0, -1);
  const Vec3d Nn = normalize_or(in.N, up), V = normalize_or(-in.P, up);
  const double lenP = length(in.P);
  const double tN = detail::clamp_angle(in.normal + normalize_angle_error(u));
  const double tV = detail::clamp_angle(
      (lenP > in.position ? std::asin(std::fmin(1.0, in.position / lenP)) : 3.141592653589793) +
      normalize_angle_error(u));
  const double ndv = dot(Nn, V);
  const double e_ndv = tN + tV + gamma(3, u);
  const Vec3d Nf = ndv < 0 ? -Nn : Nn;
  const Vec3d Cs(m.Cs[0], m.Cs[1], m.Cs[2]), Os(m.Os[0], m.Os[1], m.Os[2]);
  const Vec3d CsOs(std::fabs(Cs.x * Os.x), std::fabs(Cs.y * Os.y), std::fabs(Cs.z * Os.z));
  const Vec3d absOs(std::fabs(Os.x), std::fabs(Os.y), std::fabs(Os.z));
  switch (m.surface) {
    case SurfaceType::kShowNormal: {
      // A unit vector's components move by at most the chord of its angle.
      const double e = 0.5 * tN + gamma(2, u);
      out.bound = Vec3d(e, e, e);
      return out;
    }
    case SurfaceType::kShowST:
      if (in.st_variable) {
        out.bound = Vec3d(in.st_error[0], in.st_error[1], 0);
        return out;
      }
      [[fallthrough]];
    case SurfaceType::kShowUV: {
      const double eu =
          gamma(2, u) * (std::fabs(in.u_range[0]) + std::fabs(in.u_range[1] - in.u_range[0]));
      const double ev =
          gamma(2, u) * (std::fabs(in.v_range[0]) + std::fabs(in.v_range[1] - in.v_range[0]));
      out.bound = Vec3d(eu, ev, 0);
      return out;
    }
    case SurfaceType::kShowGrid:
    case SurfaceType::kShowMicropolygon: {
      const double e = gamma(3, u);
      out.bound = Vec3d(e, e, e);
      return out;
    }
    case SurfaceType::kConstant:
      out.bound = CsOs * gamma(1, u) + absOs * in.Cs_error;
      return out;
    case SurfaceType::kDefault:
      // Cs Os (0.2 + 0.8 |N.V|): faceforward makes it continuous at grazing.
      out.bound = CsOs * (0.8 * e_ndv + gamma(4, u)) + absOs * in.Cs_error;
      return out;
    default:
      break;
  }
  out.grazing = std::fabs(ndv) <= e_ndv;
  const detail::LightSums s = detail::light_sums(in, Nf, V, tN, tV);
  const Vec3d spec_color(std::fabs(m.specularcolor[0]), std::fabs(m.specularcolor[1]),
                         std::fabs(m.specularcolor[2]));
  const double Ka = std::fabs(m.Ka), Kd = std::fabs(m.Kd), Ks = std::fabs(m.Ks);
  // The light terms Cs multiplies (at their largest) carry its error too.
  const Vec3d absCs(std::fabs(Cs.x), std::fabs(Cs.y), std::fabs(Cs.z));
  Vec3d err, mag;
  switch (m.surface) {
    case SurfaceType::kMatte:
      err = absCs * (s.diffuse_error * Kd);
      mag = absCs * (s.ambient_mag * Ka + s.diffuse_mag * Kd);
      err += in.Cs_error * (s.ambient_mag * Ka + s.diffuse_mag * Kd);
      break;
    case SurfaceType::kMetal:
      err = absCs * (s.specular_error * Ks);
      mag = absCs * (s.ambient_mag * Ka + s.specular_mag * Ks);
      err += in.Cs_error * (s.ambient_mag * Ka + s.specular_mag * Ks);
      break;
    default:  // plastic
      err = absCs * (s.diffuse_error * Kd) + spec_color * (s.specular_error * Ks);
      mag = absCs * (s.ambient_mag * Ka + s.diffuse_mag * Kd) + spec_color * (s.specular_mag * Ks);
      err += in.Cs_error * (s.ambient_mag * Ka + s.diffuse_mag * Kd);
      break;
  }
  // The sums over the lights and the final products and additions: gamma_(lights + 6) of the
  // terms' magnitudes.
  const double rounding = gamma(in.light_count + 6, u);
  out.bound = absOs * (err + mag * rounding);
  return out;
}

}  // namespace reyes::float_error
