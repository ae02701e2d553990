// Small fixed-size vectors templated on the scalar type, usable on host and device.
// (GLM 0.9.9.8, Debian 12's version, refuses to compile under CUDA 13, so the math shared
// with the GPU uses these; host-only code such as the RIB parser uses GLM.)
#pragma once

#include <cmath>

#include "reyes/core/hd.h"

namespace reyes {

template <typename T>
struct Vec2 {
  T x, y;
  REYES_HDI Vec2() : x(0), y(0) {}
  REYES_HDI Vec2(T x_, T y_) : x(x_), y(y_) {}
};

template <typename T>
struct Vec3 {
  T x, y, z;
  REYES_HDI Vec3() : x(0), y(0), z(0) {}
  REYES_HDI Vec3(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
  template <typename U>
  REYES_HDI explicit Vec3(const Vec3<U>& o) : x(T(o.x)), y(T(o.y)), z(T(o.z)) {}
  REYES_HDI T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  REYES_HDI T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

template <typename T>
REYES_HDI Vec3<T> operator+(Vec3<T> a, Vec3<T> b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename T>
REYES_HDI Vec3<T> operator-(Vec3<T> a, Vec3<T> b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <typename T>
REYES_HDI Vec3<T> operator-(Vec3<T> a) {
  return {-a.x, -a.y, -a.z};
}
template <typename T>
REYES_HDI Vec3<T> operator*(Vec3<T> a, T s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <typename T>
REYES_HDI Vec3<T> operator*(T s, Vec3<T> a) {
  return {a.x * s, a.y * s, a.z * s};
}
template <typename T>
REYES_HDI Vec3<T> operator*(Vec3<T> a, Vec3<T> b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
template <typename T>
REYES_HDI Vec3<T>& operator+=(Vec3<T>& a, Vec3<T> b) {
  a.x += b.x;
  a.y += b.y;
  a.z += b.z;
  return a;
}
template <typename T>
REYES_HDI bool operator==(Vec3<T> a, Vec3<T> b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}
template <typename T>
REYES_HDI T dot(Vec3<T> a, Vec3<T> b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename T>
REYES_HDI Vec3<T> cross(Vec3<T> a, Vec3<T> b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T>
REYES_HDI T length(Vec3<T> a) {
  return std::sqrt(dot(a, a));
}
// Returns `fallback` for vectors too short to normalize (degenerate patches produce them).
template <typename T>
REYES_HDI Vec3<T> normalize_or(Vec3<T> a, Vec3<T> fallback) {
  T len2 = dot(a, a);
  if (!(len2 > T(0))) return fallback;
  T inv = T(1) / std::sqrt(len2);
  return a * inv;
}
template <typename T>
REYES_HDI T min3(T a, T b, T c) {
  return a < b ? (a < c ? a : c) : (b < c ? b : c);
}
template <typename T>
REYES_HDI T max3(T a, T b, T c) {
  return a > b ? (a > c ? a : c) : (b > c ? b : c);
}
template <typename T>
REYES_HDI T clamp(T v, T lo, T hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

using Vec3f = Vec3<float>;
using Vec3d = Vec3<double>;

}  // namespace reyes
