// Helpers shared by the RIB parser tests (tests/unit/rib_*_test.cpp).
#pragma once

#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "reyes/core/bezier.h"
#include "reyes/scene/rib_parser.h"

namespace rib_test {

using reyes::BezierPatch;
using reyes::Primitive;
using reyes::RibError;
using reyes::RibParseOptions;
using reyes::Scene;
using reyes::Vec3;

// The `Transform` of the teapot fixtures (teapot, mb_spin, mb_translate, displaced_teapot, ...),
// as the files write it: RenderMan's row-vector matrix, p_camera = p_world * M.
inline const double kTeapotCamera[16] = {-0.840432355,
                                         -0.243686424,
                                         -0.484035519,
                                         0,
                                         0.541916467,
                                         -0.377921631,
                                         -0.750667559,
                                         0,
                                         0,
                                         0.893192122,
                                         -0.449675253,
                                         0,
                                         0.210108089,
                                         -1.05556855,
                                         11.7132852,
                                         1};

inline Scene parse(const std::string& text, const RibParseOptions& options = {}) {
  return reyes::parse_rib_string(text, "test.rib", options);
}

inline std::string fixture(const std::string& name) {
  return std::string(REYES_FIXTURES_DIR) + "/" + name;
}

// Parses `text` expecting a RibError at line:column whose message contains `needle`.
inline void expect_error(const std::string& text, int line, int column, const std::string& needle,
                         const std::string& file = "test.rib") {
  try {
    parse(text);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const RibError& e) {
    std::string msg = e.what();
    EXPECT_EQ(e.file, file) << msg;
    EXPECT_EQ(e.line, line) << msg;
    EXPECT_EQ(e.column, column) << msg;
    std::string prefix =
        file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": error: ";
    EXPECT_EQ(msg.rfind(prefix, 0), 0u) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << "'" << needle << "' not in: " << msg;
  }
}

inline bool contains(const std::string& s, const std::string& needle) {
  return s.find(needle) != std::string::npos;
}

inline void expect_near(const Vec3<double>& a, const Vec3<double>& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

inline const std::string kWorld = "WorldBegin\n";
inline const std::string kUnitBilinear = "Patch \"bilinear\" \"P\" [0 0 0  1 0 0  0 1 0  1 1 0]\n";

// Published RenderMan basis matrices (RI spec 3.2), for direct evaluation.
inline const double kBSpline[16] = {-1 / 6., 3 / 6., -3 / 6., 1 / 6., 3 / 6., -6 / 6., 3 / 6., 0,
                                    -3 / 6., 0,      3 / 6.,  0,      1 / 6., 4 / 6.,  1 / 6., 0};
inline const double kCatmullRom[16] = {-0.5, 1.5, -1.5, 0.5, 1, -2.5, 2, -0.5,
                                       -0.5, 0,   0.5,  0,   0, 1,    0, 0};
inline const double kHermite[16] = {2, 1, -2, 1, -3, -2, 3, -1, 0, 1, 0, 0, 1, 0, 0, 0};
inline const double kPower[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
inline const double kBezier[16] = {-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0};

inline void basis_weights(const double m[16], double t, double w[4]) {
  double T[4] = {t * t * t, t * t, t, 1};
  for (int j = 0; j < 4; ++j) {
    w[j] = 0;
    for (int k = 0; k < 4; ++k) w[j] += T[k] * m[k * 4 + j];
  }
}

inline std::string matrix_text(const double m[16]) {
  std::ostringstream s;
  s.precision(17);
  s << "[";
  for (int i = 0; i < 16; ++i) s << (i ? " " : "") << m[i];
  s << "]";
  return s.str();
}

}  // namespace rib_test
