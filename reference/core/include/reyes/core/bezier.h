// Bicubic Bezier patches: evaluation, analytic derivatives and de Casteljau halving.
// Control points are stored row-major with rows running along u: p[row * 4 + col], col = u index,
// row = v index (the teapot's convention).
#pragma once

#include "reyes/core/vec.h"

namespace reyes {

template <typename T>
struct BezierPatch {
  Vec3<T> p[16];
  REYES_HDI const Vec3<T>& at(int row, int col) const { return p[row * 4 + col]; }
  REYES_HDI Vec3<T>& at(int row, int col) { return p[row * 4 + col]; }
};

// Cubic Bernstein weights at t.
template <typename T>
REYES_HDI void bernstein3(T t, T w[4]) {
  T s = T(1) - t;
  w[0] = s * s * s;
  w[1] = T(3) * t * s * s;
  w[2] = T(3) * t * t * s;
  w[3] = t * t * t;
}

// Weights of the derivative: d/dt sum(b_i B_i(t)) = sum(b_i dw_i).
template <typename T>
REYES_HDI void bernstein3_derivative(T t, T dw[4]) {
  T s = T(1) - t;
  dw[0] = T(-3) * s * s;
  dw[1] = T(3) * s * s - T(6) * t * s;
  dw[2] = T(6) * t * s - T(3) * t * t;
  dw[3] = T(3) * t * t;
}

template <typename T>
REYES_HDI Vec3<T> weighted4(const Vec3<T>& a, const Vec3<T>& b, const Vec3<T>& c, const Vec3<T>& d,
                            const T w[4]) {
  return Vec3<T>(a.x * w[0] + b.x * w[1] + c.x * w[2] + d.x * w[3],
                 a.y * w[0] + b.y * w[1] + c.y * w[2] + d.y * w[3],
                 a.z * w[0] + b.z * w[1] + c.z * w[2] + d.z * w[3]);
}

template <typename T>
struct PatchSample {
  Vec3<T> P, dPdu, dPdv;
};

// Evaluates position and both partial derivatives at (u, v) in [0,1]^2.
template <typename T>
REYES_HD PatchSample<T> evaluate_patch(const BezierPatch<T>& patch, T u, T v) {
  T wu[4], wv[4], dwu[4], dwv[4];
  bernstein3(u, wu);
  bernstein3(v, wv);
  bernstein3_derivative(u, dwu);
  bernstein3_derivative(v, dwv);
  Vec3<T> row[4], row_du[4];
  for (int r = 0; r < 4; ++r) {
    row[r] = weighted4(patch.at(r, 0), patch.at(r, 1), patch.at(r, 2), patch.at(r, 3), wu);
    row_du[r] = weighted4(patch.at(r, 0), patch.at(r, 1), patch.at(r, 2), patch.at(r, 3), dwu);
  }
  PatchSample<T> s;
  s.P = weighted4(row[0], row[1], row[2], row[3], wv);
  s.dPdu = weighted4(row_du[0], row_du[1], row_du[2], row_du[3], wv);
  s.dPdv = weighted4(row[0], row[1], row[2], row[3], dwv);
  return s;
}

// Position only, with exactly evaluate_patch's operations for P (moving grids dice their later
// keys with it).
template <typename T>
REYES_HD Vec3<T> patch_position(const BezierPatch<T>& patch, T u, T v) {
  T wu[4], wv[4];
  bernstein3(u, wu);
  bernstein3(v, wv);
  Vec3<T> row[4];
  for (int r = 0; r < 4; ++r)
    row[r] = weighted4(patch.at(r, 0), patch.at(r, 1), patch.at(r, 2), patch.at(r, 3), wu);
  return weighted4(row[0], row[1], row[2], row[3], wv);
}

// The rounding noise of a derivative of `patch`: its sums weigh four control points with weights
// up to 3 that cancel, so on a collapsed edge the derivative is a few ULPs of the largest
// coordinate, not zero, and points anywhere.
template <typename T>
REYES_HDI T derivative_noise(const BezierPatch<T>& patch) {
  T extent = T(0);
  for (int i = 0; i < 16; ++i) {
    const T m = std::fmax(std::fabs(patch.p[i].x),
                          std::fmax(std::fabs(patch.p[i].y), std::fabs(patch.p[i].z)));
    extent = std::fmax(extent, m);
  }
  const T unit_roundoff = sizeof(T) == 4 ? T(1.1920929e-7) : T(2.220446049250313e-16);
  return extent * unit_roundoff * T(64);
}

// Geometric normal dPdu x dPdv. Where a derivative vanishes (a collapsed edge, a cusp) the
// normal is taken a little way towards the patch centre, so degenerate patches still shade. A
// derivative within rounding noise of zero counts as vanished: its cross product is noise too.
template <typename T>
REYES_HD Vec3<T> patch_normal(const BezierPatch<T>& patch, const PatchSample<T>& s, T u, T v) {
  Vec3<T> n = cross(s.dPdu, s.dPdv);
  T scale = dot(s.dPdu, s.dPdu) + dot(s.dPdv, s.dPdv);
  const T noise = derivative_noise(patch);
  const bool vanishing =
      dot(s.dPdu, s.dPdu) <= noise * noise || dot(s.dPdv, s.dPdv) <= noise * noise;
  if (!vanishing && dot(n, n) > scale * scale * T(1e-12) && dot(n, n) > T(0)) return n;
  const T nudge = T(1) / T(512);
  for (int attempt = 1; attempt <= 4; ++attempt) {
    T du = (u < T(0.5) ? nudge : -nudge) * T(attempt);
    T dv = (v < T(0.5) ? nudge : -nudge) * T(attempt);
    PatchSample<T> t = evaluate_patch(patch, u + du, v + dv);
    Vec3<T> m = cross(t.dPdu, t.dPdv);
    if (dot(m, m) > T(0)) return m;
  }
  return n;
}

// Halves one cubic (a,b,c,d) at t = 1/2. Exact up to one rounding per midpoint, and the
// same sequence of operations on every device.
template <typename T>
REYES_HDI void de_casteljau_half(const Vec3<T> in[4], Vec3<T> left[4], Vec3<T> right[4]) {
  const T h = T(0.5);
  Vec3<T> ab = (in[0] + in[1]) * h, bc = (in[1] + in[2]) * h, cd = (in[2] + in[3]) * h;
  Vec3<T> abc = (ab + bc) * h, bcd = (bc + cd) * h;
  Vec3<T> mid = (abc + bcd) * h;
  left[0] = in[0];
  left[1] = ab;
  left[2] = abc;
  left[3] = mid;
  right[0] = mid;
  right[1] = bcd;
  right[2] = cd;
  right[3] = in[3];
}

// Splits the patch at u = 1/2 (split_in_u) or v = 1/2 into the lower and upper halves.
template <typename T>
REYES_HD void split_patch(const BezierPatch<T>& in, bool split_in_u, BezierPatch<T>& lo,
                          BezierPatch<T>& hi) {
  for (int k = 0; k < 4; ++k) {
    Vec3<T> curve[4], a[4], b[4];
    for (int i = 0; i < 4; ++i) curve[i] = split_in_u ? in.at(k, i) : in.at(i, k);
    de_casteljau_half(curve, a, b);
    for (int i = 0; i < 4; ++i) {
      if (split_in_u) {
        lo.at(k, i) = a[i];
        hi.at(k, i) = b[i];
      } else {
        lo.at(i, k) = a[i];
        hi.at(i, k) = b[i];
      }
    }
  }
}

template <typename T, typename U>
REYES_HD BezierPatch<T> convert_patch(const BezierPatch<U>& in) {
  BezierPatch<T> out;
  for (int i = 0; i < 16; ++i) out.p[i] = Vec3<T>(in.p[i]);
  return out;
}

}  // namespace reyes
