// SubdivisionMesh -> bicubic Bezier patches through OpenSubdiv (subdivision_patches.h).
#include "subdivision_patches.h"

#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/far/error.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <unordered_map>

namespace reyes::rib {

namespace {

constexpr int kLimitApproximationLevel = 6;

using namespace OpenSubdiv;
using Refiner = Far::TopologyRefiner;
using Surface = Bfr::Surface<double>;

// OpenSubdiv reports through process-wide callbacks; a conversion collects them while it holds
// this lock (the RIB reader may run on several threads in tests).
std::mutex g_osd_lock;
thread_local std::vector<std::string>* t_osd_errors = nullptr;
thread_local std::vector<std::string>* t_osd_warnings = nullptr;

void on_osd_error(Far::ErrorType, const char* message) {
  if (t_osd_errors) t_osd_errors->push_back(message);
}
void on_osd_warning(const char* message) {
  if (t_osd_warnings) t_osd_warnings->push_back(std::string("OpenSubdiv: ") + message);
}

// A point PrimvarRefiner can interpolate.
struct RefinedPoint {
  double p[3];
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const RefinedPoint& s, double w) {
    p[0] += w * s.p[0], p[1] += w * s.p[1], p[2] += w * s.p[2];
  }
};

Sdc::Options scheme_options(const SubdivisionMeshInput& m) {
  Sdc::Options o;
  o.SetVtxBoundaryInterpolation(m.boundary == BoundaryInterpolation::kNone
                                    ? Sdc::Options::VTX_BOUNDARY_NONE
                                : m.boundary == BoundaryInterpolation::kEdgeOnly
                                    ? Sdc::Options::VTX_BOUNDARY_EDGE_ONLY
                                    : Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  o.SetCreasingMethod(m.chaikin ? Sdc::Options::CREASE_CHAIKIN : Sdc::Options::CREASE_UNIFORM);
  return o;
}

// One mesh's topology as OpenSubdiv's descriptor (it keeps pointers into `m`).
struct Topology {
  std::vector<int> sizes, vertices, crease_pairs, corners, holes;
  std::vector<float> crease_weights, corner_weights;
  int num_vertices = 0;
};

std::unique_ptr<Refiner> make_refiner(const Topology& t, const Sdc::Options& options) {
  Far::TopologyDescriptor d;
  d.numVertices = t.num_vertices;
  d.numFaces = int(t.sizes.size());
  d.numVertsPerFace = t.sizes.data();
  d.vertIndicesPerFace = t.vertices.data();
  d.numCreases = int(t.crease_weights.size());
  d.creaseVertexIndexPairs = t.crease_pairs.data();
  d.creaseWeights = t.crease_weights.data();
  d.numCorners = int(t.corners.size());
  d.cornerVertexIndices = t.corners.data();
  d.cornerWeights = t.corner_weights.data();
  d.numHoles = int(t.holes.size());
  d.holeIndices = t.holes.data();
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  return std::unique_ptr<Refiner>(
      Factory::Create(d, Factory::Options(Sdc::SCHEME_CATMARK, options)));
}

// Level `level` of a refined mesh as a base mesh of its own: its faces, the sharpness OpenSubdiv
// carried down to its edges and vertices, and its holes.
Topology level_topology(const Far::TopologyLevel& l) {
  Topology t;
  t.num_vertices = l.GetNumVertices();
  for (int f = 0; f < l.GetNumFaces(); ++f) {
    const Far::ConstIndexArray fv = l.GetFaceVertices(f);
    t.sizes.push_back(fv.size());
    for (int i = 0; i < fv.size(); ++i) t.vertices.push_back(fv[i]);
    if (l.IsFaceHole(f)) t.holes.push_back(f);
  }
  for (int e = 0; e < l.GetNumEdges(); ++e) {
    const float s = l.GetEdgeSharpness(e);
    if (s <= 0) continue;
    const Far::ConstIndexArray ev = l.GetEdgeVertices(e);
    t.crease_pairs.push_back(ev[0]), t.crease_pairs.push_back(ev[1]);
    t.crease_weights.push_back(s);
  }
  for (int v = 0; v < l.GetNumVertices(); ++v) {
    const float s = l.GetVertexSharpness(v);
    if (s > 0) t.corners.push_back(v), t.corner_weights.push_back(s);
  }
  return t;
}

Topology input_topology(const SubdivisionMeshInput& m) {
  Topology t;
  t.num_vertices = int(m.points.size());
  t.sizes = m.face_sizes;
  t.vertices = m.face_vertices;
  t.crease_pairs = m.crease_edges;
  t.crease_weights = m.crease_sharpness;
  t.corners = m.corners;
  t.corner_weights = m.corner_sharpness;
  t.holes = m.holes;
  return t;
}

// --- Where each refined face lies in its base face's Ptex coordinates ---

struct Affine {
  double o[2], a[2], b[2];  // (s, t) -> o + s a + t b
  void apply(const double st[2], double out[2]) const {
    for (int i = 0; i < 2; ++i) out[i] = o[i] + st[0] * a[i] + st[1] * b[i];
  }
};

// The child face `child` (of level l) in its parent's coordinates: each of its vertices is the
// child of a parent corner, of a parent edge (its midpoint) or of the parent face (its centre).
// A quad parent's coordinates are its own; a parent that is not a quad (only at the base) has a
// sub-face per corner, normalized: corner (0, 0), next edge's midpoint (1, 0), centre (1, 1),
// previous edge's midpoint (0, 1).
Affine child_in_parent(const Refiner& r, int l, int child, int* subface) {
  const Far::TopologyLevel& pl = r.GetLevel(l - 1);
  const int parent = r.GetLevel(l).GetFaceParentFace(child);
  const Far::ConstIndexArray pv = pl.GetFaceVertices(parent), pe = pl.GetFaceEdges(parent);
  const int n = pv.size();
  const Far::ConstIndexArray cv = r.GetLevel(l).GetFaceVertices(child);
  static const double kQuad[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  int corner = -1;
  for (int j = 0; j < n && corner < 0; ++j)
    for (int k = 0; k < cv.size(); ++k)
      if (cv[k] == pl.GetVertexChildVertex(pv[j])) corner = j;
  if (subface) *subface = n == 4 ? 0 : corner;
  double pos[4][2];
  for (int k = 0; k < 4; ++k) {
    const int w = cv[k];
    for (int j = 0; j < n; ++j) {
      const int jn = (j + 1) % n;
      if (n == 4) {
        if (w == pl.GetVertexChildVertex(pv[j]))
          pos[k][0] = kQuad[j][0], pos[k][1] = kQuad[j][1];
        else if (w == pl.GetEdgeChildVertex(pe[j]))
          pos[k][0] = (kQuad[j][0] + kQuad[jn][0]) / 2,
          pos[k][1] = (kQuad[j][1] + kQuad[jn][1]) / 2;
      } else if (j == corner) {
        const int jp = (j + n - 1) % n;
        if (w == pl.GetVertexChildVertex(pv[j])) pos[k][0] = 0, pos[k][1] = 0;
        if (w == pl.GetEdgeChildVertex(pe[j])) pos[k][0] = 1, pos[k][1] = 0;
        if (w == pl.GetEdgeChildVertex(pe[jp])) pos[k][0] = 0, pos[k][1] = 1;
      }
    }
    if (w == pl.GetFaceChildVertex(parent)) pos[k][0] = n == 4 ? 0.5 : 1, pos[k][1] = pos[k][0];
  }
  Affine m;
  for (int i = 0; i < 2; ++i)
    m.o[i] = pos[0][i], m.a[i] = pos[1][i] - pos[0][i], m.b[i] = pos[3][i] - pos[0][i];
  return m;
}

std::vector<PtexPlace> ptex_places(const Refiner& r, int level) {
  std::vector<PtexPlace> places(size_t(r.GetLevel(0).GetNumFaces()));
  for (size_t f = 0; f < places.size(); ++f) places[f].base_face = int(f);
  for (int l = 1; l <= level; ++l) {
    const Far::TopologyLevel& cl = r.GetLevel(l);
    std::vector<PtexPlace> next(size_t(cl.GetNumFaces()));
    for (int f = 0; f < cl.GetNumFaces(); ++f) {
      int subface = 0;
      const Affine c = child_in_parent(r, l, f, &subface);
      const PtexPlace& p = places[size_t(cl.GetFaceParentFace(f))];
      PtexPlace& q = next[size_t(f)];
      q.base_face = p.base_face;
      q.subface = l == 1 ? subface : p.subface;
      for (int i = 0; i < 2; ++i) {
        q.origin[i] = p.origin[i] + c.o[0] * p.axis_s[i] + c.o[1] * p.axis_t[i];
        q.axis_s[i] = c.a[0] * p.axis_s[i] + c.a[1] * p.axis_t[i];
        q.axis_t[i] = c.b[0] * p.axis_s[i] + c.b[1] * p.axis_t[i];
      }
    }
    places = std::move(next);
  }
  return places;
}

// --- One refined face's patch ---

// Where a face's corners and edges sit in its 4 x 4 net: corner i, and edge i's two inner
// points from corner i towards corner i + 1.
const int kCornerAt[4][2] = {{0, 0}, {0, 3}, {3, 3}, {3, 0}};
const int kEdgeAt[4][2][2] = {
    {{0, 1}, {0, 2}}, {{1, 3}, {2, 3}}, {{3, 2}, {3, 1}}, {{2, 0}, {1, 0}}};

// The Bezier points of the cubic through samples at t = 0, 1/3, 2/3, 1 (exact inverse of the
// Bernstein matrix at those parameters).
void interpolate_cubic(const Vec3<double> s[4], Vec3<double> b[4]) {
  b[0] = s[0];
  b[1] = (-5.0 / 6) * s[0] + 3.0 * s[1] + (-1.5) * s[2] + (1.0 / 3) * s[3];
  b[2] = (1.0 / 3) * s[0] + (-1.5) * s[1] + 3.0 * s[2] + (-5.0 / 6) * s[3];
  b[3] = s[3];
}

// A regular surface of 16 distinct control points is one interior uniform B-spline patch. A
// regular patch on a boundary or a crease also has 16, some repeated: Bfr evaluates it with a
// boundary-adjusted basis, which the plain B-spline conversion would not reproduce.
bool is_interior_bspline(const Surface& surface) {
  if (!surface.IsRegular() || surface.GetNumControlPoints() != 16) return false;
  Far::Index ids[16];
  surface.GetControlPointIndices(ids);
  std::sort(ids, ids + 16);
  return std::adjacent_find(ids, ids + 16) == ids + 16;
}

BezierPatch<double> interpolating_patch(const Surface& surface, const std::vector<double>& pp) {
  Vec3<double> samples[4][4], rows[4][4];
  const Surface::PointDescriptor desc(3);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const double uv[2] = {i / 3.0, j / 3.0};
      double P[3];
      surface.Evaluate(uv, pp.data(), desc, P);
      samples[j][i] = {P[0], P[1], P[2]};
    }
  for (int j = 0; j < 4; ++j) interpolate_cubic(samples[j], rows[j]);
  BezierPatch<double> patch;
  for (int i = 0; i < 4; ++i) {
    const Vec3<double> column[4] = {rows[0][i], rows[1][i], rows[2][i], rows[3][i]};
    Vec3<double> b[4];
    interpolate_cubic(column, b);
    for (int j = 0; j < 4; ++j) patch.at(j, i) = b[j];
  }
  return patch;
}

// Largest distance between `patch` (with its shared boundary) and the limit surface on a 17 x 17
// grid of parameters i / 16, boundary included.
double fit_error(const BezierPatch<double>& patch, const Surface& surface,
                 const std::vector<double>& pp) {
  double worst = 0;
  for (int j = 0; j <= 16; ++j)
    for (int i = 0; i <= 16; ++i) {
      const double uv[2] = {i / 16.0, j / 16.0};
      double P[3];
      surface.Evaluate(uv, pp.data(), Surface::PointDescriptor(3), P);
      const Vec3<double> at = evaluate_patch(patch, uv[0], uv[1]).P;
      worst = std::max(worst, length(at - Vec3<double>(P[0], P[1], P[2])));
    }
  return worst;
}

// Shared corners and boundary curves: the first face to reach a vertex or an edge sets it, the
// others take it (edge points stored from the edge's first vertex to its second).
struct SharedBoundaries {
  std::unordered_map<int, Vec3<double>> corner;
  std::unordered_map<int, std::pair<Vec3<double>, Vec3<double>>> edge;

  void share(const Far::TopologyLevel& l, int face, BezierPatch<double>& patch) {
    const Far::ConstIndexArray fv = l.GetFaceVertices(face), fe = l.GetFaceEdges(face);
    for (int i = 0; i < 4; ++i) {
      Vec3<double>& c = patch.at(kCornerAt[i][0], kCornerAt[i][1]);
      const auto [it, fresh] = corner.emplace(fv[i], c);
      if (!fresh) c = it->second;
    }
    for (int i = 0; i < 4; ++i) {
      Vec3<double>& b1 = patch.at(kEdgeAt[i][0][0], kEdgeAt[i][0][1]);
      Vec3<double>& b2 = patch.at(kEdgeAt[i][1][0], kEdgeAt[i][1][1]);
      const bool forward = l.GetEdgeVertices(fe[i])[0] == fv[i];
      const auto [it, fresh] = edge.emplace(fe[i], forward ? std::pair(b1, b2) : std::pair(b2, b1));
      if (!fresh) {
        b1 = forward ? it->second.first : it->second.second;
        b2 = forward ? it->second.second : it->second.first;
      }
    }
  }
};

// The faces around an interior vertex of valence 2 with an infinitely sharp edge (a "pillow" of
// two faces with a sharp crease): OpenSubdiv 3.5's Bfr writes past an array building their
// irregular surface (valgrind: PatchBuilder::gatherIrregularSourcePoints), so they are skipped.
std::vector<bool> faces_bfr_mishandles(const Far::TopologyLevel& l) {
  std::vector<bool> unsafe(size_t(l.GetNumFaces()), false);
  for (int v = 0; v < l.GetNumVertices(); ++v) {
    const Far::ConstIndexArray faces = l.GetVertexFaces(v), edges = l.GetVertexEdges(v);
    if (faces.size() != 2 || l.IsVertexBoundary(v)) continue;
    bool sharp = false;
    for (int e = 0; e < edges.size(); ++e) sharp = sharp || l.IsEdgeInfSharp(edges[e]);
    if (sharp)
      for (int f = 0; f < faces.size(); ++f) unsafe[size_t(faces[f])] = true;
  }
  return unsafe;
}

std::vector<RefinedPoint> refined_points(const std::vector<Vec3<double>>& in, const Refiner& r,
                                         int level) {
  std::vector<RefinedPoint> points(in.size());
  for (size_t i = 0; i < points.size(); ++i) points[i] = {{in[i].x, in[i].y, in[i].z}};
  if (level == 0) return points;
  Far::PrimvarRefinerReal<double> primvars(r);
  for (int l = 1; l <= level; ++l) {
    std::vector<RefinedPoint> next(size_t(r.GetLevel(l).GetNumVertices()));
    primvars.Interpolate(l, points, next);
    points = std::move(next);
  }
  return points;
}

// The patch of refined face `f` for the refined values `points` (positions or a vertex
// variable): exact for an interior B-spline face, else interpolating the limit surface.
BezierPatch<double> face_patch(const Surface& surface, const std::vector<RefinedPoint>& points,
                               bool exact, std::vector<double>& pp) {
  const Surface::PointDescriptor desc(3);
  pp.resize(size_t(surface.GetNumPatchPoints()) * 3);
  surface.PreparePatchPoints(&points[0].p[0], desc, pp.data(), desc);
  if (!exact) return interpolating_patch(surface, pp);
  Vec3<double> cv[16];
  for (int i = 0; i < 16; ++i) cv[i] = {pp[3 * i], pp[3 * i + 1], pp[3 * i + 2]};
  return bspline_to_bezier(cv);
}

SubdivisionResult convert_level(const SubdivisionMeshInput& m, Refiner& base, int level) {
  // The refined points and the refined mesh as a base of its own (Bfr reads a base level).
  base.Unrefine();
  Refiner* refined = &base;
  if (level > 0) {
    Refiner::UniformOptions options(level);
    options.fullTopologyInLastLevel = true;
    refined->RefineUniform(options);
  }
  const std::vector<RefinedPoint> points = refined_points(m.points, *refined, level);
  std::vector<std::vector<RefinedPoint>> channels;
  for (const auto& channel : m.vertex_channels)
    channels.push_back(refined_points(channel, *refined, level));
  const Far::TopologyLevel& top = refined->GetLevel(level);
  const Topology t = level_topology(top);
  std::unique_ptr<Refiner> as_base = level > 0 ? make_refiner(t, base.GetSchemeOptions()) : nullptr;
  const Refiner& surface_mesh = as_base ? *as_base : base;
  if (!as_base && level > 0) throw std::runtime_error("OpenSubdiv refused the refined mesh");
  // Bfr's default approximation of irregular faces (2 levels, then Gregory patches) is itself
  // up to 1e-3 of the face off the limit next to an extraordinary vertex: the fit samples a
  // finer one.
  Bfr::SurfaceFactory::Options limit_options;
  limit_options.SetApproxLevelSmooth(kLimitApproximationLevel)
      .SetApproxLevelSharp(kLimitApproximationLevel);
  Bfr::RefinerSurfaceFactory<> factory(surface_mesh, limit_options);
  const std::vector<PtexPlace> places = ptex_places(*refined, level);

  SubdivisionResult out;
  out.level = level;
  const std::vector<bool> unsafe = faces_bfr_mishandles(surface_mesh.GetLevel(0));
  std::vector<double> pp;
  Surface surface;
  SharedBoundaries shared;
  std::vector<SharedBoundaries> shared_channels(channels.size());
  for (int f = 0; f < top.GetNumFaces(); ++f) {
    if (unsafe[size_t(f)]) {
      ++out.faces_skipped;
      continue;
    }
    if (!factory.InitVertexSurface(f, &surface)) {
      ++out.faces_without_limit;
      continue;
    }
    SubdivisionPatch sp;
    sp.place = places[size_t(f)];
    sp.exact = is_interior_bspline(surface);
    for (size_t c = 0; c < channels.size(); ++c) {
      sp.channels.push_back(face_patch(surface, channels[c], sp.exact, pp));
      shared_channels[c].share(top, f, sp.channels.back());
    }
    sp.patch = face_patch(surface, points, sp.exact, pp);
    ++(sp.exact ? out.exact : out.fitted);
    shared.share(top, f, sp.patch);
    if (!sp.exact) out.fit_error = std::max(out.fit_error, fit_error(sp.patch, surface, pp));
    out.patches.push_back(sp);
  }
  return out;
}

double bounding_diagonal(const std::vector<Vec3<double>>& points) {
  if (points.empty()) return 0;
  Vec3<double> lo = points[0], hi = points[0];
  for (const Vec3<double>& p : points)
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
  return length(hi - lo);
}

// What OpenSubdiv would not survive (it asserts rather than reports): indices out of range.
void check_input(const SubdivisionMeshInput& m) {
  const auto fail = [](const std::string& what) { throw std::runtime_error(what); };
  size_t total = 0;
  for (int n : m.face_sizes) {
    if (n < 3) fail("a face with " + std::to_string(n) + " vertices (at least 3)");
    total += size_t(n);
  }
  if (total != m.face_vertices.size()) fail("the face vertex counts do not add up to the indices");
  const auto check = [&](const std::vector<int>& ids, size_t limit, const char* what) {
    for (int i : ids)
      if (i < 0 || size_t(i) >= limit)
        fail(std::string(what) + " index " + std::to_string(i) + " out of range (" +
             std::to_string(limit) + ")");
  };
  check(m.face_vertices, m.points.size(), "vertex");
  check(m.crease_edges, m.points.size(), "crease vertex");
  check(m.corners, m.points.size(), "corner vertex");
  check(m.holes, m.face_sizes.size(), "hole face");
  if (m.crease_edges.size() != 2 * m.crease_sharpness.size() ||
      m.corners.size() != m.corner_sharpness.size())
    fail("a crease or corner without its sharpness");
}

}  // namespace

BezierPatch<double> bspline_to_bezier(const Vec3<double> cv[16]) {
  // Uniform cubic B-spline segment -> Bezier: rows of M are the Bezier points' weights.
  static const double M[4][4] = {{1.0 / 6, 4.0 / 6, 1.0 / 6, 0},
                                 {0, 2.0 / 3, 1.0 / 3, 0},
                                 {0, 1.0 / 3, 2.0 / 3, 0},
                                 {0, 1.0 / 6, 4.0 / 6, 1.0 / 6}};
  Vec3<double> rows[4][4];  // M applied along s
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      Vec3<double> sum;
      for (int k = 0; k < 4; ++k) sum += M[i][k] * cv[j * 4 + k];
      rows[j][i] = sum;
    }
  BezierPatch<double> patch;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      Vec3<double> sum;
      for (int k = 0; k < 4; ++k) sum += M[j][k] * rows[k][i];
      patch.at(j, i) = sum;
    }
  return patch;
}

SubdivisionResult subdivision_patches(const SubdivisionMeshInput& m, int level, double tolerance,
                                      size_t max_patches) {
  check_input(m);
  std::lock_guard<std::mutex> lock(g_osd_lock);
  std::vector<std::string> errors, warnings;
  t_osd_errors = &errors, t_osd_warnings = &warnings;
  Far::SetErrorCallback(on_osd_error);
  Far::SetWarningCallback(on_osd_warning);
  struct Reset {
    ~Reset() { t_osd_errors = nullptr, t_osd_warnings = nullptr; }
  } reset;

  const Topology t = input_topology(m);
  std::unique_ptr<Refiner> base = make_refiner(t, scheme_options(m));
  if (!base || !errors.empty())
    throw std::runtime_error("OpenSubdiv refused the mesh: " +
                             (errors.empty() ? std::string("no reason given") : errors[0]));
  const bool all_quads =
      std::all_of(m.face_sizes.begin(), m.face_sizes.end(), [](int n) { return n == 4; });
  const double diagonal = bounding_diagonal(m.points);
  int first = level == kAutoLevel ? (all_quads ? 0 : 1) : std::max(level, all_quads ? 0 : 1);
  int last = level == kAutoLevel ? kMaxSubdivisionLevel : first;
  // Ptex faces (a quad is one, an n-gon n): level 1 makes that many quads, each level 4 times
  // more (a mesh of quads only: that many at level 0).
  size_t ptex = 0;
  for (int n : m.face_sizes) ptex += n == 4 ? 1 : size_t(n);
  const auto patches_at = [&](int l) { return ptex << (2 * (all_quads ? l : l - 1)); };
  while (last > first && patches_at(last) > max_patches) --last;
  if (patches_at(first) > max_patches) {
    int lowered = all_quads ? 0 : 1;
    while (lowered < first && patches_at(lowered + 1) <= max_patches) ++lowered;
    warnings.push_back("level " + std::to_string(first) + " would make " +
                       std::to_string(patches_at(first)) + " patches (at most " +
                       std::to_string(max_patches) + " per mesh): refined " +
                       std::to_string(lowered) + " times instead");
    first = last = lowered;
  }
  SubdivisionResult out;
  for (int l = first; l <= last; ++l) {
    out = convert_level(m, *base, l);
    out.diagonal = diagonal;
    out.tolerance = tolerance;
    out.met_tolerance = out.fit_error <= tolerance * diagonal;
    if (out.met_tolerance) break;
  }
  if (!errors.empty()) throw std::runtime_error("OpenSubdiv: " + errors[0]);
  if (out.faces_skipped > 0)
    warnings.push_back("skipped " + std::to_string(out.faces_skipped) +
                       " refined faces around a vertex of valence 2 on an infinitely sharp edge "
                       "(OpenSubdiv 3.5 cannot evaluate them)");
  out.warnings = warnings;
  return out;
}

}  // namespace reyes::rib
