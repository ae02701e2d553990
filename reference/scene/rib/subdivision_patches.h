// Catmull-Clark subdivision meshes (RISpec 3.2 SubdivisionMesh) as bicubic Bezier patches in
// object space, so Bound/Split/Dice treat them like any patch on both backends. OpenSubdiv does
// the subdivision (Far for topology and uniform refinement, Bfr for the limit surface); this file
// only turns its limit surface into patches:
//
// 1. The mesh is refined uniformly `level` times (Far::TopologyRefiner::RefineUniform): every
//    face of the refined mesh becomes one patch, so neighbouring patches always meet edge to
//    edge (no T-junction for crack-free dicing to miss). A mesh with a face that is not a quad
//    is refined at least once (Catmull-Clark makes every face a quad).
// 2. A refined face whose limit surface is one regular bicubic B-spline patch (Bfr::Surface::
//    IsRegular with 16 control points: its one-ring is regular, smooth and interior) becomes
//    that patch's Bezier form exactly (bspline_to_bezier).
// 3. Any other face (next to an extraordinary vertex, a crease, a corner or a boundary) becomes
//    the bicubic that interpolates its limit surface at the 4 x 4 parameters {0, 1/3, 2/3, 1}^2.
//    That is exact where the limit surface is a polynomial patch (regular boundary and crease
//    faces) and an approximation elsewhere, whose distance to the limit surface is measured on
//    a 17 x 17 grid of parameters, boundary included (`fit_error`).
// 4. Corners and boundary curves are computed once per refined vertex and edge (from the first
//    face that has them) and written into every patch that shares them, bit for bit, so
//    crack-free dicing closes every seam.
//
// With level kAutoLevel the level is the smallest in [0, kMaxSubdivisionLevel] whose fit error is
// at most `tolerance` (default kSubdivisionTolerance) of the mesh's bounding-box diagonal (the
// last one otherwise, reported in the result). The fit error falls by about 0.4x (valence 3) to
// 0.6x (valence 8) per level next to an extraordinary vertex, where the limit surface is not
// polynomial; elsewhere the patches are exact.
#pragma once

#include <string>
#include <vector>

#include "reyes/core/bezier.h"
#include "reyes/core/vec.h"

namespace reyes::rib {

constexpr int kAutoLevel = -1;
constexpr int kMaxSubdivisionLevel = 5;
constexpr double kSubdivisionTolerance = 5e-4;  // of the bounding-box diagonal
// At most this many patches per mesh by default (RibParseOptions::max_subdivision_patches): a
// level that would make more is not used (the automatic choice stops below it; an explicit level
// is lowered to it, with a warning in the result).
constexpr size_t kMaxSubdivisionPatches = size_t(1) << 22;

// How the boundary is interpolated (RenderMan's "interpolateboundary" tag).
enum class BoundaryInterpolation {
  kNone,           // 0: faces on the boundary have no limit surface (RenderMan's default)
  kEdgeAndCorner,  // 1: boundary edges are sharp creases, corner vertices sharp
  kEdgeOnly,       // 2: boundary edges are sharp creases, corners smooth
};

struct SubdivisionMeshInput {
  std::vector<int> face_sizes;     // vertices per face
  std::vector<int> face_vertices;  // their indices, face after face
  std::vector<Vec3<double>> points;
  std::vector<int> crease_edges;        // vertex pairs
  std::vector<float> crease_sharpness;  // one per pair
  std::vector<int> corners;
  std::vector<float> corner_sharpness;  // one per corner
  std::vector<int> holes;               // face indices
  BoundaryInterpolation boundary = BoundaryInterpolation::kNone;
  bool chaikin = false;  // creasemethod "chaikin" (otherwise "normal")
  // Vertex-class primitive variables, one value per point each, subdivided with the points.
  std::vector<std::vector<Vec3<double>>> vertex_channels;
};

// Where a patch lies on the base mesh: the patch's (s, t) maps to the base face's Ptex
// coordinates (x, y) = origin + s * axis_s + t * axis_t, normalized to [0, 1]^2 within Ptex
// sub-face `subface` of a face that is not a quad (its sub-face per corner, as Bfr::
// Parameterization's sub-faces), and within the face itself for a quad (subface 0).
struct PtexPlace {
  int base_face = 0;
  int subface = 0;
  double origin[2] = {0, 0}, axis_s[2] = {1, 0}, axis_t[2] = {0, 1};
};

struct SubdivisionPatch {
  BezierPatch<double> patch;  // (s, t) = (u, v) of the patch: row t, column s
  PtexPlace place;
  bool exact = false;  // a regular B-spline patch converted exactly
  // One per vertex channel of the input: its limit surface as a patch over the same (s, t),
  // converted the same way (exact or interpolated) with shared corners and edges.
  std::vector<BezierPatch<double>> channels;
};

struct SubdivisionResult {
  std::vector<SubdivisionPatch> patches;
  int level = 0;                 // uniform refinements
  size_t exact = 0, fitted = 0;  // patches of each kind
  size_t faces_without_limit =
      0;                     // refined faces that are holes or lie on an uninterpolated boundary
  size_t faces_skipped = 0;  // around a valence-2 vertex on a sharp edge (Bfr cannot evaluate them)
  double fit_error = 0;      // largest measured distance of a fitted patch to the limit surface
  double diagonal = 0;       // of the control points' bounding box
  double tolerance = kSubdivisionTolerance;  // relative to the diagonal
  bool met_tolerance = true;                 // fit_error <= tolerance * diagonal
  // OpenSubdiv's topology warnings (non-manifold, ...), and a level lowered to the patch limit.
  std::vector<std::string> warnings;
};

// Fails (std::runtime_error with OpenSubdiv's message) on topology OpenSubdiv refuses.
SubdivisionResult subdivision_patches(const SubdivisionMeshInput& mesh, int level = kAutoLevel,
                                      double tolerance = kSubdivisionTolerance,
                                      size_t max_patches = kMaxSubdivisionPatches);

// The Bezier form of the uniform bicubic B-spline patch with control points `cv` (row-major
// 4 x 4, row t, column s; Bfr's order for a regular patch).
BezierPatch<double> bspline_to_bezier(const Vec3<double> cv[16]);

}  // namespace reyes::rib
