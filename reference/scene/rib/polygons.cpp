// Polygon requests (RISpec 3.2 section 5.2): Polygon, GeneralPolygon, PointsPolygons and
// PointsGeneralPolygons. Each polygon becomes object-space bilinear patches (degree-elevated
// to bicubic Bezier) that go through Parser::add_patch like any Patch:
// - a planar, strictly convex quadrilateral: one patch, u along its first edge, v along its
//   last, so dPdu x dPdv follows the vertex winding (RenderMan's polygon orientation);
// - a triangle: one patch whose v = 1 edge collapses onto the third vertex;
// - anything else (more vertices, concave, non-planar, holes): ear-clipped triangles
//   (polygon_triangulation.h), each a collapsed patch as above, wound like the outer loop.
// Primitive variables (Cs, N, st: vertex, varying, facevarying, uniform, constant) become patches
// of values interpolated exactly as the positions (bilinear on a quad, linear on a triangle).
// Neighbouring faces of a mesh that share two vertices get bit-identical boundary curves
// (bilinear_to_bezier is symmetric in an edge's ends), so crack-free dicing keeps the mesh
// watertight; diagonals between ear-clipped triangles are such edges too.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <unordered_map>

#include "mesh_arguments.h"
#include "parser_state.h"
#include "points.h"
#include "polygon_triangulation.h"

namespace reyes::rib {

namespace {

// The vertices of `r`: `expected` of them, or (0) as many as "P" holds.
std::vector<Vec3<double>> read_vertices(Parser& p, const Request& r,
                                        const std::vector<Param>& params, size_t expected) {
  return read_points(p, r, params, expected, "a polygon", "vertex",
                     "the vertices are divided by w (exact for polygons)");
}

BezierPatch<double> quad_patch(const Vec3<double>& a, const Vec3<double>& b, const Vec3<double>& c,
                               const Vec3<double>& d) {
  const Vec3<double> corners[4] = {a, b, d, c};  // u runs a->b, v runs a->d
  return bilinear_to_bezier(corners);
}

BezierPatch<double> triangle_patch(const Vec3<double>& a, const Vec3<double>& b,
                                   const Vec3<double>& c) {
  const Vec3<double> corners[4] = {a, b, c, c};
  BezierPatch<double> patch = bilinear_to_bezier(corners);
  // The collapsed v = 1 row exactly at c (the elevation's c*2/3 + c*1/3 can be an ulp off).
  for (int col = 0; col < 4; ++col) patch.at(3, col) = c;
  return patch;
}

// What one request's faces came to, reported once the request is done.
struct FaceTally {
  size_t faces = 0, skipped = 0, non_planar = 0, dropped_holes = 0;
  PolygonProblem first_problem = PolygonProblem::kNone;
  size_t first_problem_face = 0;
  double worst_plane_distance = 0;
};

// One piece's patch of the values `value(point index)`: its positions' patch (quad_patch or
// triangle_patch) for positions, and the same interpolation of a variable.
template <typename Value>
BezierPatch<double> piece_patch(const PolygonPiece& piece, const Value& value) {
  const auto& v = piece.v;
  return piece.count == 4 ? quad_patch(value(v[0]), value(v[1]), value(v[2]), value(v[3]))
                          : triangle_patch(value(v[0]), value(v[1]), value(v[2]));
}

// A face's primitive variables at its pieces' vertices. `corner_base`: the index of the face's
// first corner among the request's face corners (facevarying values follow the loops' order).
struct FaceVariables {
  const MeshVariables& vars;
  size_t face, corner_base;
  std::unordered_map<int, size_t> corner_of_point;  // the first corner at each point

  FaceVariables(const MeshVariables& v, size_t f, size_t base,
                const std::vector<std::vector<int>>& loops)
      : vars(v), face(f), corner_base(base) {
    size_t corner = 0;
    for (const auto& loop : loops)
      for (int point : loop) corner_of_point.emplace(point, corner++);
  }
  BezierPatch<double> patch(const MeshVariable& var, const PolygonPiece& piece) const {
    return piece_patch(piece, [&](int point) {
      return var.at(face, corner_base + corner_of_point.at(point), size_t(point));
    });
  }
  PrimitiveVariables<double> of(const PolygonPiece& piece) const {
    PrimitiveVariables<double> out;
    out.mask = vars.mask();
    if (vars.Cs.given) out.Cs = patch(vars.Cs, piece);
    if (vars.N.given) out.N = patch(vars.N, piece);
    if (vars.st.given) out.st = patch(vars.st, piece);
    return out;
  }
};

void add_face(Parser& p, const Request& r, const std::vector<Vec3<double>>& pts,
              const std::vector<std::vector<int>>& loops, const MeshVariables& vars,
              size_t corner_base, FaceTally& tally) {
  const size_t face = tally.faces++;
  const PolygonDecomposition d = decompose_polygon(pts, loops);
  tally.dropped_holes += size_t(d.dropped_holes);
  if (d.problem != PolygonProblem::kNone) {
    if (tally.skipped++ == 0) tally.first_problem = d.problem, tally.first_problem_face = face;
    p.count_skipped_request(r);
    return;
  }
  // Each motion key is decomposed on its own; a triangle or a convex quad is one piece at every
  // key, but ear clipping could cut another polygon differently at each and blend unrelated
  // pieces: refused rather than blurred wrong.
  const bool one_piece =
      loops.size() == 1 && d.pieces.size() == 1 && size_t(d.pieces[0].count) == loops[0].size();
  if (p.in_motion() && !one_piece)
    fail_at(r, "face " + std::to_string(face) + " of " + r.name +
                   " inside MotionBegin is not a triangle or a planar convex quad: its "
                   "triangulation could differ between motion keys (only those can move)");
  if (d.non_planar) {
    ++tally.non_planar;
    tally.worst_plane_distance = std::max(tally.worst_plane_distance, d.plane_distance);
  }
  const std::optional<FaceVariables> face_vars =
      vars.any() ? std::optional<FaceVariables>(std::in_place, vars, face, corner_base, loops)
                 : std::nullopt;
  for (const PolygonPiece& piece : d.pieces) {
    const BezierPatch<double> patch =
        piece_patch(piece, [&](int point) { return pts[size_t(point)]; });
    if (face_vars) {
      const PrimitiveVariables<double> pv = face_vars->of(piece);
      p.add_patch(r, patch, 0, 1, 0, 1, &pv);
    } else {
      p.add_patch(r, patch, 0, 1, 0, 1);
    }
  }
}

void report(Parser& p, const Request& r, const FaceTally& tally) {
  const bool mesh = r.name == "PointsPolygons" || r.name == "PointsGeneralPolygons";
  if (tally.skipped > 0) {
    const std::string which = mesh ? "skipped " + std::to_string(tally.skipped) + " of " +
                                         plural(tally.faces, "face") + " (face " +
                                         std::to_string(tally.first_problem_face) + ": "
                                   : "skipped a degenerate polygon (";
    p.warn_once(r, "degenerate " + r.name + " " + describe(tally.first_problem),
                r.name + ": " + which + describe(tally.first_problem) +
                    "); later ones are skipped and counted without a message");
  }
  if (tally.non_planar > 0) {
    char distance[80];
    std::snprintf(distance, sizeof distance,
                  "%.3g of the polygon's size off its best-fit plane; tolerance %g",
                  tally.worst_plane_distance, kPolygonPlanarTolerance);
    p.warn_once(r, "non-planar " + r.name,
                r.name + ": " + plural(tally.non_planar, "non-planar polygon") + " (a vertex " +
                    distance + "): triangulated in the best-fit plane, each triangle flat");
  }
  if (tally.dropped_holes > 0)
    p.warn_once(r, "degenerate hole " + r.name,
                r.name + ": ignored " + plural(tally.dropped_holes, "hole loop") +
                    " with fewer than 3 distinct vertices or zero area (it removes nothing)");
}

const std::initializer_list<const char*> kKnownParams = {"P",  "Pw", "N", "Cs",
                                                         "Os", "st", "s", "t"};

std::vector<int> iota_loop(size_t first, size_t count) {
  std::vector<int> loop(count);
  for (size_t i = 0; i < count; ++i) loop[i] = int(first + i);
  return loop;
}

void polygon(Parser& p, const Request& r) {
  ArgReader a(r);
  const std::vector<Param> params = a.params();
  p.check_params(r, params, kKnownParams);
  const std::vector<Vec3<double>> pts = read_vertices(p, r, params, 0);
  const MeshVariables vars = read_variables(p, r, params, ClassSizes{1, pts.size(), pts.size()});
  if (!p.in_world_or_warn(r)) return;
  FaceTally tally;
  add_face(p, r, pts, {iota_loop(0, pts.size())}, vars, 0, tally);
  report(p, r, tally);
}

void general_polygon(Parser& p, const Request& r) {
  ArgReader a(r);
  const Value* counts_at = a.peek();
  const std::vector<int> nverts = read_integers(r, a, "vertices per loop", 3);
  if (nverts.empty())
    fail_at(r, *counts_at, "expected at least one loop (the outer boundary), got an empty array");
  const std::vector<Param> params = a.params();
  p.check_params(r, params, kKnownParams);
  const size_t total = sum_of(nverts);
  const std::vector<Vec3<double>> pts = read_vertices(p, r, params, total);
  const MeshVariables vars = read_variables(p, r, params, ClassSizes{1, total, total});
  if (!p.in_world_or_warn(r)) return;
  std::vector<std::vector<int>> loops;
  size_t first = 0;
  for (int n : nverts) loops.push_back(iota_loop(first, size_t(n))), first += size_t(n);
  FaceTally tally;
  add_face(p, r, pts, loops, vars, 0, tally);
  report(p, r, tally);
}

// The loops of each face of a PointsGeneralPolygons (or PointsPolygons: one loop per face).
void add_mesh_faces(Parser& p, const Request& r, const std::vector<Vec3<double>>& pts,
                    const std::vector<int>& nloops, const std::vector<int>& nverts,
                    const std::vector<int>& ids, const MeshVariables& vars) {
  FaceTally tally;
  size_t loop_index = 0, id_index = 0;
  for (int loops_in_face : nloops) {
    const size_t corner_base = id_index;
    std::vector<std::vector<int>> loops;
    for (int l = 0; l < loops_in_face; ++l) {
      const size_t n = size_t(nverts[loop_index++]);
      loops.emplace_back(ids.begin() + long(id_index), ids.begin() + long(id_index + n));
      id_index += n;
    }
    add_face(p, r, pts, loops, vars, corner_base, tally);
  }
  report(p, r, tally);
}

void points_polygons(Parser& p, const Request& r) {
  ArgReader a(r);
  const std::vector<int> nverts = read_integers(r, a, "vertices per face", 3);
  const Value* ids_at = a.peek();
  const std::vector<int> ids = read_integers(r, a, "vertex indices", 0);
  if (ids.size() != sum_of(nverts))
    fail_at(r, *ids_at,
            "expected " + plural(sum_of(nverts), "vertex index", "vertex indices") +
                " (the sum of the vertex counts per face), got " + std::to_string(ids.size()));
  const std::vector<Param> params = a.params();
  p.check_params(r, params, kKnownParams);
  const std::vector<Vec3<double>> pts = read_vertices(p, r, params, 0);
  check_indices(r, *ids_at, ids, pts.size());
  const MeshVariables vars =
      read_variables(p, r, params, ClassSizes{nverts.size(), pts.size(), ids.size()});
  if (!p.in_world_or_warn(r)) return;
  add_mesh_faces(p, r, pts, std::vector<int>(nverts.size(), 1), nverts, ids, vars);
}

void points_general_polygons(Parser& p, const Request& r) {
  ArgReader a(r);
  const std::vector<int> nloops = read_integers(r, a, "loops per face", 1);
  const Value* nverts_at = a.peek();
  const std::vector<int> nverts = read_integers(r, a, "vertices per loop", 3);
  if (nverts.size() != sum_of(nloops))
    fail_at(r, *nverts_at,
            "expected " + plural(sum_of(nloops), "loop vertex count") +
                " (the sum of the loop counts per face), got " + std::to_string(nverts.size()));
  const Value* ids_at = a.peek();
  const std::vector<int> ids = read_integers(r, a, "vertex indices", 0);
  if (ids.size() != sum_of(nverts))
    fail_at(r, *ids_at,
            "expected " + plural(sum_of(nverts), "vertex index", "vertex indices") +
                " (the sum of the vertex counts per loop), got " + std::to_string(ids.size()));
  const std::vector<Param> params = a.params();
  p.check_params(r, params, kKnownParams);
  const std::vector<Vec3<double>> pts = read_vertices(p, r, params, 0);
  check_indices(r, *ids_at, ids, pts.size());
  const MeshVariables vars =
      read_variables(p, r, params, ClassSizes{nloops.size(), pts.size(), ids.size()});
  if (!p.in_world_or_warn(r)) return;
  add_mesh_faces(p, r, pts, nloops, nverts, ids, vars);
}

}  // namespace

void add_polygon_handlers(HandlerTable& t) {
  t["Polygon"] = polygon;
  t["GeneralPolygon"] = general_polygon;
  t["PointsPolygons"] = points_polygons;
  t["PointsGeneralPolygons"] = points_general_polygons;
}

}  // namespace reyes::rib
