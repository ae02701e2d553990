// An independent statement of what the renderer's built-in shading must compute: the RenderMan
// standard surfaces and lights (RI spec 3.2, as docs/rib-subset.md lists them) written here in
// double with GLM, plus Bezier and bilinear patch evaluation by Bernstein polynomials. Nothing
// here calls the renderer's shading, Bezier or camera code, so a test comparing the two catches
// a change in either. Each light and surface also writes itself as RIB, so a test scene and its
// expected values come from one description.
#pragma once

#include <array>
#include <cmath>
#include <glm/glm.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace reyes::test::shading {

using glm::dvec3;

struct RefLight {
  enum Kind { kAmbient, kDistant, kPoint } kind = kAmbient;
  double intensity = 1;
  dvec3 lightcolor{1, 1, 1};
  dvec3 from{0, 0, 0}, to{0, 0, 1};  // camera space (the test scenes have no camera transform)

  dvec3 color() const { return intensity * lightcolor; }
  std::string rib() const {
    std::ostringstream s;
    s.precision(17);
    const char* name = kind == kAmbient   ? "ambientlight"
                       : kind == kDistant ? "distantlight"
                                          : "pointlight";
    s << "LightSource \"" << name << "\" 1 \"intensity\" [" << intensity << "] \"lightcolor\" ["
      << lightcolor.x << " " << lightcolor.y << " " << lightcolor.z << "]";
    if (kind != kAmbient) s << " \"from\" [" << from.x << " " << from.y << " " << from.z << "]";
    if (kind == kDistant) s << " \"to\" [" << to.x << " " << to.y << " " << to.z << "]";
    return s.str() + "\n";
  }
};

inline RefLight ambient(double intensity) {
  RefLight l;
  l.intensity = intensity;
  return l;
}
inline RefLight distant(double intensity, dvec3 from, dvec3 to, dvec3 colour = {1, 1, 1}) {
  RefLight l;
  l.kind = RefLight::kDistant;
  l.intensity = intensity;
  l.from = from;
  l.to = to;
  l.lightcolor = colour;
  return l;
}
inline RefLight point(double intensity, dvec3 from, dvec3 colour = {1, 1, 1}) {
  RefLight l;
  l.kind = RefLight::kPoint;
  l.intensity = intensity;
  l.from = from;
  l.lightcolor = colour;
  return l;
}

// A standard surface with the RI spec's defaults for the parameters a RIB file leaves out.
struct RefSurface {
  enum Kind { kConstant, kMatte, kPlastic, kMetal, kShowNormal, kDefault } kind = kMatte;
  dvec3 Cs{1, 1, 1};
  double Ka = 1, Kd = 1, Ks = 0.5, roughness = 0.1;
  dvec3 specularcolor{1, 1, 1};
  std::string params;  // the parameter list as written in the RIB (empty: all defaults)

  std::string rib() const {
    static const char* names[] = {"constant", "matte",      "plastic",
                                  "metal",    "shownormal", "defaultsurface"};
    std::ostringstream s;
    s.precision(17);
    s << "Color [" << Cs.x << " " << Cs.y << " " << Cs.z << "]\nSurface \"" << names[kind] << "\" "
      << params << "\n";
    return s.str();
  }
  const char* name() const {
    static const char* names[] = {"constant", "matte",      "plastic",
                                  "metal",    "shownormal", "defaultsurface"};
    return names[kind];
  }
};

inline RefSurface constant_surface(dvec3 Cs) {
  RefSurface m;
  m.kind = RefSurface::kConstant;
  m.Cs = Cs;
  return m;
}
inline RefSurface matte(dvec3 Cs, double Ka = 1, double Kd = 1, bool explicit_params = true) {
  RefSurface m;
  m.kind = RefSurface::kMatte;
  m.Cs = Cs;
  m.Ka = Ka;
  m.Kd = Kd;
  if (explicit_params) {
    std::ostringstream s;
    s.precision(17);
    s << "\"Ka\" [" << Ka << "] \"Kd\" [" << Kd << "]";
    m.params = s.str();
  }
  return m;
}
// plastic with every parameter given, or (explicit_params false) with the spec's defaults
// Ka 1, Kd 0.5, Ks 0.5, roughness 0.1, specularcolor 1.
inline RefSurface plastic(dvec3 Cs, double Ka, double Kd, double Ks, double roughness,
                          dvec3 specularcolor) {
  RefSurface m;
  m.kind = RefSurface::kPlastic;
  m.Cs = Cs;
  m.Ka = Ka, m.Kd = Kd, m.Ks = Ks, m.roughness = roughness, m.specularcolor = specularcolor;
  std::ostringstream s;
  s.precision(17);
  s << "\"Ka\" [" << Ka << "] \"Kd\" [" << Kd << "] \"Ks\" [" << Ks << "] \"roughness\" ["
    << roughness << "] \"specularcolor\" [" << specularcolor.x << " " << specularcolor.y << " "
    << specularcolor.z << "]";
  m.params = s.str();
  return m;
}
inline RefSurface default_plastic(dvec3 Cs) {
  RefSurface m;
  m.kind = RefSurface::kPlastic;
  m.Cs = Cs;
  m.Ka = 1, m.Kd = 0.5, m.Ks = 0.5, m.roughness = 0.1;
  return m;
}
inline RefSurface metal(dvec3 Cs, double Ka, double Ks, double roughness) {
  RefSurface m;
  m.kind = RefSurface::kMetal;
  m.Cs = Cs;
  m.Ka = Ka, m.Ks = Ks, m.roughness = roughness;
  std::ostringstream s;
  s.precision(17);
  s << "\"Ka\" [" << Ka << "] \"Ks\" [" << Ks << "] \"roughness\" [" << roughness << "]";
  m.params = s.str();
  return m;
}
inline RefSurface surface_of_kind(RefSurface::Kind kind, dvec3 Cs) {
  RefSurface m;
  m.kind = kind;
  m.Cs = Cs;
  return m;
}

// Ci at camera-space point P with normal N (any length; `N` is the outward normal, which only
// shownormal shows) seen from the eye at the origin. The standard shaders:
//   Nf = faceforward(normalize(N), I), V = -normalize(I), I = P
//   ambient() = sum of ambient lights' Cl
//   diffuse(Nf) = sum over lights with Nf.L > 0 of Cl * Nf.L
//   specular(Nf, V, roughness) = sum over those lights of Cl * max(0, Nf.H)^(1/roughness),
//     H = normalize(L + V)
//   distantlight: L = from - to (towards the light), Cl = intensity * lightcolor
//   pointlight: L = from - P, Cl = intensity * lightcolor / (L.L)
//   constant: Cs; matte: Cs (Ka ambient + Kd diffuse); metal: Cs (Ka ambient + Ks specular);
//   plastic: Cs (Ka ambient + Kd diffuse) + specularcolor Ks specular;
//   defaultsurface: Cs (0.2 + 0.8 Nf.V); shownormal: normalize(N) / 2 + 1/2.
inline dvec3 shade(const RefSurface& m, const std::vector<RefLight>& lights, dvec3 P, dvec3 N) {
  const dvec3 Nn = glm::normalize(N);
  const dvec3 V = -glm::normalize(P);
  const dvec3 Nf = glm::dot(Nn, V) < 0 ? -Nn : Nn;
  switch (m.kind) {
    case RefSurface::kConstant:
      return m.Cs;
    case RefSurface::kShowNormal:
      return Nn * 0.5 + 0.5;
    case RefSurface::kDefault:
      return m.Cs * (0.2 + 0.8 * glm::dot(Nf, V));
    default:
      break;
  }
  dvec3 amb(0), diff(0), spec(0);
  for (const RefLight& l : lights) {
    dvec3 Cl = l.color();
    if (l.kind == RefLight::kAmbient) {
      amb += Cl;
      continue;
    }
    dvec3 L;
    if (l.kind == RefLight::kDistant) {
      L = glm::normalize(l.from - l.to);
    } else {
      const dvec3 d = l.from - P;
      Cl /= glm::dot(d, d);
      L = glm::normalize(d);
    }
    const double ndotl = glm::dot(Nf, L);
    if (ndotl <= 0) continue;
    diff += Cl * ndotl;
    const dvec3 H = glm::normalize(L + V);
    spec += Cl * std::pow(std::max(0.0, glm::dot(Nf, H)), 1 / m.roughness);
  }
  switch (m.kind) {
    case RefSurface::kMatte:
      return m.Cs * (m.Ka * amb + m.Kd * diff);
    case RefSurface::kMetal:
      return m.Cs * (m.Ka * amb + m.Ks * spec);
    default:
      return m.Cs * (m.Ka * amb + m.Kd * diff) + m.specularcolor * m.Ks * spec;
  }
}

// Where a light's N.L is within `eps` of 0 the standard shaders' specular term jumps (a light
// counts only when N.L > 0, and then adds Cl * (N.H)^(1/roughness), which need not be small):
// there float rounding decides, so a comparison must leave such points out.
inline bool on_specular_terminator(const RefSurface& m, const std::vector<RefLight>& lights,
                                   dvec3 P, dvec3 N, double eps = 1e-4) {
  if (m.kind != RefSurface::kPlastic && m.kind != RefSurface::kMetal) return false;
  const dvec3 Nn = glm::normalize(N);
  const dvec3 Nf = glm::dot(Nn, -P) < 0 ? -Nn : Nn;
  for (const RefLight& l : lights) {
    if (l.kind == RefLight::kAmbient) continue;
    const dvec3 L = glm::normalize(l.kind == RefLight::kDistant ? l.from - l.to : l.from - P);
    if (std::fabs(glm::dot(Nf, L)) < eps) return true;
  }
  return false;
}

// A bicubic Bezier patch, control points row-major with rows along u (p[v * 4 + u]), evaluated
// by Bernstein polynomials: position and dPdu x dPdv.
struct RefPatch {
  std::array<dvec3, 16> p;
  bool bilinear = false;  // then only p[0], p[3], p[12], p[15] (the corners) are used

  static void bernstein(double t, double w[4], double dw[4]) {
    const double s = 1 - t;
    w[0] = s * s * s, w[1] = 3 * t * s * s, w[2] = 3 * t * t * s, w[3] = t * t * t;
    dw[0] = -3 * s * s, dw[1] = 3 * s * s - 6 * t * s, dw[2] = 6 * t * s - 3 * t * t,
    dw[3] = 3 * t * t;
  }
  dvec3 position(double u, double v) const {
    dvec3 P, du, dv;
    evaluate(u, v, P, du, dv);
    return P;
  }
  dvec3 normal(double u, double v) const {
    dvec3 P, du, dv;
    evaluate(u, v, P, du, dv);
    return glm::cross(du, dv);
  }
  void evaluate(double u, double v, dvec3& P, dvec3& du, dvec3& dv) const {
    if (bilinear) {
      const dvec3 &a = p[0], &b = p[3], &c = p[12], &d = p[15];
      P = (a * (1 - u) + b * u) * (1 - v) + (c * (1 - u) + d * u) * v;
      du = (b - a) * (1 - v) + (d - c) * v;
      dv = (c * (1 - u) + d * u) - (a * (1 - u) + b * u);
      return;
    }
    double wu[4], dwu[4], wv[4], dwv[4];
    bernstein(u, wu, dwu);
    bernstein(v, wv, dwv);
    P = du = dv = dvec3(0);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        P += p[size_t(r * 4 + c)] * (wv[r] * wu[c]);
        du += p[size_t(r * 4 + c)] * (wv[r] * dwu[c]);
        dv += p[size_t(r * 4 + c)] * (dwv[r] * wu[c]);
      }
  }
  std::string rib() const {
    std::ostringstream s;
    s.precision(17);
    s << "Patch \"" << (bilinear ? "bilinear" : "bicubic") << "\" \"P\" [";
    for (int i = 0; i < 16; ++i) {
      if (bilinear && i != 0 && i != 3 && i != 12 && i != 15) continue;
      s << p[size_t(i)].x << " " << p[size_t(i)].y << " " << p[size_t(i)].z << "  ";
    }
    return s.str() + "]\n";
  }
};

inline RefPatch bilinear_patch(dvec3 u0v0, dvec3 u1v0, dvec3 u0v1, dvec3 u1v1) {
  RefPatch p;
  p.bilinear = true;
  p.p.fill(dvec3(0));
  p.p[0] = u0v0, p.p[3] = u1v0, p.p[12] = u0v1, p.p[15] = u1v1;
  return p;
}

// A unit sphere centred at the origin from 8 bicubic patches (4 quarters around z, 2
// hemispheres), quarter circles with k = 0.5522847498 (radial error < 0.03%), each patch's
// dPdu x dPdv pointing outwards (lower hemispheres run u the other way round).
inline std::vector<RefPatch> unit_sphere_patches() {
  const double k = 0.5522847498;
  const double arc[4][2] = {{1, 0}, {1, k}, {k, 1}, {0, 1}};  // (cos, sin) control polygon
  std::vector<RefPatch> out;
  for (int hemisphere = 0; hemisphere < 2; ++hemisphere)
    for (int quarter = 0; quarter < 4; ++quarter) {
      RefPatch p;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
          const int cu = hemisphere == 0 ? c : 3 - c;
          const double x = arc[cu][0], y = arc[cu][1];
          // Quarter turns by swapping coordinates, exactly, so neighbours share their edges bit
          // for bit (+ 0.0 turns -0 into 0).
          const double qx[4] = {x, -y, -x, y}, qy[4] = {y, x, -y, -x};
          const double ring = arc[r][0], height = arc[r][1] * (hemisphere == 0 ? 1 : -1);
          p.p[size_t(r * 4 + c)] =
              dvec3(qx[quarter] * ring + 0.0, qy[quarter] * ring + 0.0, height + 0.0);
        }
      out.push_back(p);
    }
  return out;
}

}  // namespace reyes::test::shading
