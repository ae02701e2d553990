// RenderMan spline bases (RiBezierBasis, RiBSplineBasis, RiCatmullRomBasis, RiHermiteBasis,
// RiPowerBasis or an explicit matrix) and their exact conversion to bicubic Bezier patches.
#pragma once

#include <string>

#include "reyes/core/bezier.h"

namespace reyes::rib {

// A basis matrix M: a curve segment is [t^3 t^2 t 1] * M * [G0 G1 G2 G3]^T.
struct Basis {
  double m[4][4];
  std::string name;  // "bezier", ..., or "explicit"
};

// Looks up a basis by its RenderMan name; false if unknown. `step` gets the conventional step.
bool basis_by_name(const std::string& name, Basis& basis, int& step);
Basis bezier_basis();
Basis basis_from_array(const double values[16]);  // row-major, as written in the RIB file

// The 4x4 matrix C = Mbezier^-1 * M that turns 4 control points in basis M into the 4 Bezier
// control points of the same cubic. For the named bases C is written out exactly, so shared
// control points of neighbouring mesh cells give bit-identical shared edges.
struct BezierConversion {
  double c[4][4];
  bool identity = false;
};
BezierConversion bezier_conversion(const Basis& basis);

// Converts a 4x4 window of control points g[row * 4 + col] (col along u, row along v) in the
// u and v bases to a Bezier patch (object space, before any transform).
BezierPatch<double> convert_to_bezier(const Vec3<double> g[16], const BezierConversion& cu,
                                      const BezierConversion& cv);

// A bilinear patch (corners in RIB order: (u0,v0) (u1,v0) (u0,v1) (u1,v1)) as the bicubic
// Bezier patch that is exactly the same surface (degree elevation).
BezierPatch<double> bilinear_to_bezier(const Vec3<double> corners[4]);

}  // namespace reyes::rib
