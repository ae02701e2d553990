// The height map of fixtures/plateau_height.exr, as a formula: tests/tools/make_height_map.cpp
// writes the file from it, and the tests check the file and the renders against it.
#pragma once

namespace reyes::test {

constexpr int kPlateauMapSize = 64;  // texels on a side

// 0 below a, 1 above b, the cubic smoothstep between.
inline double smoothstep(double a, double b, double x) {
  const double t = x <= a ? 0.0 : x >= b ? 1.0 : (x - a) / (b - a);
  return t * t * (3.0 - 2.0 * t);
}

// A square plateau: 1 on [0.375, 0.625]^2, 0 outside [0.125, 0.875]^2, smooth ramps between.
inline double plateau_profile(double s) {
  return smoothstep(0.125, 0.375, s) * (1.0 - smoothstep(0.625, 0.875, s));
}
inline double plateau_height(double s, double t) {
  return plateau_profile(s) * plateau_profile(t);
}

// Texel (i, j) of the map: the height at its centre.
inline float plateau_texel(int i, int j) {
  return float(plateau_height((i + 0.5) / kPlateauMapSize, (j + 0.5) / kPlateauMapSize));
}

}  // namespace reyes::test
