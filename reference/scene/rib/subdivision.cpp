// SubdivisionMesh (RISpec 3.2 section 5.5): its arguments and tags, then the Bezier patches of
// subdivision_patches.h, each added like a Patch (transform, motion, orientation, displacement
// and shading as for any primitive).
//
//   SubdivisionMesh "catmull-clark" [nvertices] [vertices] [tags] [nargs] [intargs] [floatargs]
//                   ([stringargs]) "P" [...] ...
//
// The tag arrays may be left out together. nargs holds two counts per tag (integers, floats), or
// three (and strings, read from a stringargs array after floatargs).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "mesh_arguments.h"
#include "parser_state.h"
#include "points.h"
#include "subdivision_patches.h"

namespace reyes::rib {

namespace {

struct Tags {
  std::vector<std::string> names;
  std::vector<int> counts;  // per tag: integers, floats (and strings when per_tag is 3)
  int per_tag = 2;
  std::vector<int> ints;
  std::vector<double> floats;
  std::vector<std::string> strings;
  const Value* at = nullptr;  // the tags array: where tag errors point
};

std::vector<double> read_floats(const Request& r, ArgReader& a, const char* what) {
  const Value* v = a.peek();
  if (!v || !v->is_array || !v->is_numeric())
    fail_at(r, v ? *v : r.args.back(),
            std::string("expected an array of numbers (") + what + ")" +
                (v ? ", got " + v->describe() : ""));
  return a.numbers(v->numbers.size(), what);
}

Tags read_tags(const Request& r, ArgReader& a) {
  Tags t;
  const Value* next = a.peek();
  if (!next || !next->is_array) return t;  // no tags: the parameter list follows
  t.at = next;
  t.names = a.strings("tag names");
  const Value* counts_at = a.peek();
  t.counts = read_integers(r, a, "nargs: argument counts per tag", 0);
  if (t.counts.size() != 2 * t.names.size() && t.counts.size() != 3 * t.names.size())
    fail_at(r, *counts_at,
            "nargs needs 2 counts per tag (integers, floats) or 3 (and strings): " +
                plural(t.names.size(), "tag") + ", got " + std::to_string(t.counts.size()));
  t.per_tag = t.names.empty() ? 2 : int(t.counts.size() / t.names.size());
  t.ints = read_integers(r, a, "intargs", 0);
  t.floats = read_floats(r, a, "floatargs");
  if (t.per_tag == 3) t.strings = a.strings("stringargs");
  size_t ni = 0, nf = 0, ns = 0;
  for (size_t i = 0; i < t.names.size(); ++i) {
    ni += size_t(t.counts[size_t(t.per_tag) * i]);
    nf += size_t(t.counts[size_t(t.per_tag) * i + 1]);
    if (t.per_tag == 3) ns += size_t(t.counts[3 * i + 2]);
  }
  if (ni != t.ints.size() || nf != t.floats.size() || ns != t.strings.size())
    fail_at(r, *counts_at,
            "nargs asks for " + std::to_string(ni) + " integers, " + std::to_string(nf) +
                " floats and " + std::to_string(ns) + " strings; the arrays hold " +
                std::to_string(t.ints.size()) + ", " + std::to_string(t.floats.size()) + " and " +
                std::to_string(t.strings.size()));
  return t;
}

// One tag's arguments, checked against what it takes.
struct Tag {
  std::string name;
  std::vector<int> ints;
  std::vector<double> floats;
  std::vector<std::string> strings;
};

[[noreturn]] void tag_error(const Request& r, const Tags& t, size_t index,
                            const std::string& what) {
  fail_at(r, *t.at, "tag " + std::to_string(index) + " (\"" + t.names[index] + "\") " + what);
}

void need_counts(const Request& r, const Tags& t, size_t i, const Tag& g, size_t min_ints,
                 size_t max_ints, const std::vector<size_t>& float_counts) {
  if (g.ints.size() < min_ints || g.ints.size() > max_ints)
    tag_error(r, t, i,
              "takes " +
                  (min_ints == max_ints
                       ? std::to_string(min_ints)
                       : std::to_string(min_ints) + " to " +
                             (max_ints > 1000000 ? std::string("any") : std::to_string(max_ints))) +
                  " integers, got " + std::to_string(g.ints.size()));
  for (size_t n : float_counts)
    if (g.floats.size() == n) return;
  std::string allowed;
  for (size_t n : float_counts) allowed += (allowed.empty() ? "" : " or ") + std::to_string(n);
  tag_error(r, t, i, "takes " + allowed + " floats, got " + std::to_string(g.floats.size()));
}

void check_vertex(const Request& r, const Tags& t, size_t i, int v, size_t points) {
  if (size_t(v) >= points)
    tag_error(r, t, i,
              "names vertex " + std::to_string(v) + ", but \"P\" holds " +
                  plural(points, "vertex", "vertices"));
}

void check_sharpness(const Request& r, const Tags& t, size_t i, double s) {
  if (!(s >= 0) || !std::isfinite(s))
    tag_error(r, t, i, "has sharpness " + std::to_string(s) + ": expected a finite value >= 0");
}

// Applies the tags to `m`; unknown ones are warned and counted.
void apply_tags(Parser& p, const Request& r, const Tags& t, SubdivisionMeshInput& m) {
  const size_t points = m.points.size(), faces = m.face_sizes.size();
  size_t ii = 0, fi = 0, si = 0;
  constexpr size_t kAny = size_t(1) << 40;
  for (size_t i = 0; i < t.names.size(); ++i) {
    Tag g;
    g.name = t.names[i];
    const size_t ni = size_t(t.counts[size_t(t.per_tag) * i]);
    const size_t nf = size_t(t.counts[size_t(t.per_tag) * i + 1]);
    const size_t ns = t.per_tag == 3 ? size_t(t.counts[3 * i + 2]) : 0;
    g.ints.assign(t.ints.begin() + long(ii), t.ints.begin() + long(ii + ni));
    g.floats.assign(t.floats.begin() + long(fi), t.floats.begin() + long(fi + nf));
    g.strings.assign(t.strings.begin() + long(si), t.strings.begin() + long(si + ns));
    ii += ni, fi += nf, si += ns;
    if (g.name == "crease") {
      need_counts(r, t, i, g, 2, kAny, {1});
      check_sharpness(r, t, i, g.floats[0]);
      for (size_t k = 0; k < g.ints.size(); ++k) check_vertex(r, t, i, g.ints[k], points);
      for (size_t k = 0; k + 1 < g.ints.size(); ++k) {
        m.crease_edges.push_back(g.ints[k]), m.crease_edges.push_back(g.ints[k + 1]);
        m.crease_sharpness.push_back(float(g.floats[0]));
      }
    } else if (g.name == "corner") {
      need_counts(r, t, i, g, 1, kAny, {1, g.ints.size()});
      for (size_t k = 0; k < g.ints.size(); ++k) {
        check_vertex(r, t, i, g.ints[k], points);
        const double s = g.floats[g.floats.size() == 1 ? 0 : k];
        check_sharpness(r, t, i, s);
        m.corners.push_back(g.ints[k]), m.corner_sharpness.push_back(float(s));
      }
    } else if (g.name == "hole") {
      need_counts(r, t, i, g, 1, kAny, {0});
      for (int f : g.ints) {
        if (size_t(f) >= faces)
          tag_error(
              r, t, i,
              "names face " + std::to_string(f) + ", but the mesh has " + plural(faces, "face"));
        m.holes.push_back(f);
      }
    } else if (g.name == "interpolateboundary") {
      need_counts(r, t, i, g, 0, 1, {0});
      const int mode = g.ints.empty() ? 1 : g.ints[0];
      if (mode > 2) tag_error(r, t, i, "is " + std::to_string(mode) + ": expected 0, 1 or 2");
      m.boundary = mode == 0   ? BoundaryInterpolation::kNone
                   : mode == 1 ? BoundaryInterpolation::kEdgeAndCorner
                               : BoundaryInterpolation::kEdgeOnly;
    } else if (g.name == "creasemethod") {
      if (g.strings.size() != 1 || (g.strings[0] != "normal" && g.strings[0] != "chaikin"))
        tag_error(r, t, i,
                  "takes one string, \"normal\" or \"chaikin\" (nargs with 3 counts per tag and "
                  "a stringargs array)");
      m.chaikin = g.strings[0] == "chaikin";
    } else if (g.name == "facevaryinginterpolateboundary") {
      need_counts(r, t, i, g, 0, 1, {0});
      p.warn_once(r, "SubdivisionMesh tag " + g.name,
                  "SubdivisionMesh: tag \"" + g.name +
                      "\" has no effect: facevarying variables are bilinear over each face");
    } else {
      ++p.scene.skipped["SubdivisionMesh tag \"" + g.name + "\""];
      p.warn_once(r, "SubdivisionMesh tag " + g.name,
                  "SubdivisionMesh: unknown tag \"" + g.name +
                      "\" ignored (supported: crease, corner, hole, interpolateboundary, "
                      "creasemethod, facevaryinginterpolateboundary)");
    }
  }
}

// The mesh's uniform refinement level: the Attribute's, or chosen by the tolerance; inside
// MotionBegin the first key's for every key (the keys must have the same patches).
int refinement_level(Parser& p) {
  if (p.attributes.subdivision_level != kAutoLevel) return p.attributes.subdivision_level;
  return p.in_motion() ? p.motion_subdivision_level : kAutoLevel;
}

void report(Parser& p, const Request& r, const SubdivisionResult& s) {
  for (const std::string& w : s.warnings)
    p.warn_once(r, "SubdivisionMesh " + w, "SubdivisionMesh: " + w);
  if (!s.met_tolerance && refinement_level(p) == kAutoLevel) {
    char msg[240];
    std::snprintf(msg, sizeof msg,
                  "SubdivisionMesh: at the largest automatic level (%d) the fitted patches are "
                  "%.3g of the mesh's size from the limit surface (tolerance %g); set Attribute "
                  "\"subdivision\" \"level\" to refine further or \"tolerance\" to accept it",
                  s.level, s.fit_error / s.diagonal, s.tolerance);
    p.warn_once(r, "SubdivisionMesh tolerance", msg);
  }
  if (s.patches.empty())
    p.warn(r,
           "SubdivisionMesh has no limit surface (every face is a hole or on an uninterpolated "
           "boundary); nothing to draw");
  SubdivisionSummary& sum = p.scene.subdivision;
  ++sum.meshes;
  sum.patches += s.patches.size();
  sum.exact += s.exact;
  sum.fitted += s.fitted;
  sum.max_level = std::max(sum.max_level, s.level);
  if (s.diagonal > 0)
    sum.worst_fit_relative = std::max(sum.worst_fit_relative, s.fit_error / s.diagonal);
}

const std::initializer_list<const char*> kKnownParams = {"P",  "Pw", "N", "Cs",
                                                         "Os", "st", "s", "t"};

// --- Primitive variables ---
// "vertex" variables are subdivided with the points (SubdivisionMeshInput::vertex_channels);
// the others are interpolated bilinearly over each base face as RISpec defines varying and
// facevarying data (a face that is not a quad: over each of its sub-faces, whose corners take the
// corner's value, the two edge midpoints' and the face centre's averages), and constant or
// uniform ones are constant.

// The variables given with the "vertex" class, in the order Cs, N, st.
std::vector<const MeshVariable*> vertex_class(const MeshVariables& vars) {
  std::vector<const MeshVariable*> out;
  for (const MeshVariable* v : {&vars.Cs, &vars.N, &vars.st})
    if (v->given && v->storage == StorageClass::kVertex) out.push_back(v);
  return out;
}

std::vector<Vec3<double>> items(const MeshVariable& var) {
  std::vector<Vec3<double>> out(var.values.size() / size_t(var.width));
  for (size_t i = 0; i < out.size(); ++i) out[i] = var.item(i);
  return out;
}

std::vector<size_t> face_corner_offsets(const std::vector<int>& nverts) {
  std::vector<size_t> out(nverts.size());
  size_t sum = 0;
  for (size_t f = 0; f < nverts.size(); ++f) out[f] = sum, sum += size_t(nverts[f]);
  return out;
}

// A non-vertex variable at parameters (s, t) of patch `sp`, bilinear over its base face (or the
// base face's sub-face) in Ptex coordinates.
Vec3<double> face_value(const MeshVariable& var, const SubdivisionPatch& sp, double s, double t,
                        const std::vector<int>& nverts, const std::vector<int>& ids,
                        const std::vector<size_t>& first_corner) {
  const size_t face = size_t(sp.place.base_face), n = size_t(nverts[face]);
  const auto corner = [&](size_t k) {
    const size_t c = first_corner[face] + k % n;
    return var.at(face, c, size_t(ids[c]));
  };
  Vec3<double> q[4];  // the values at (0, 0), (1, 0), (1, 1), (0, 1)
  if (n == 4) {
    for (size_t k = 0; k < 4; ++k) q[k] = corner(k);
  } else {
    const size_t k = size_t(sp.place.subface);
    Vec3<double> centre;
    for (size_t j = 0; j < n; ++j) centre += corner(j);
    q[0] = corner(k);
    q[1] = (corner(k) + corner(k + 1)) * 0.5;
    q[2] = centre * (1.0 / double(n));
    q[3] = (corner(k + n - 1) + corner(k)) * 0.5;
  }
  const PtexPlace& pl = sp.place;
  const double x = pl.origin[0] + s * pl.axis_s[0] + t * pl.axis_t[0];
  const double y = pl.origin[1] + s * pl.axis_s[1] + t * pl.axis_t[1];
  return q[0] * ((1 - x) * (1 - y)) + q[1] * (x * (1 - y)) + q[2] * (x * y) + q[3] * ((1 - x) * y);
}

PrimitiveVariables<double> patch_variables(const MeshVariables& vars,
                                           const std::vector<const MeshVariable*>& smooth,
                                           const SubdivisionPatch& sp,
                                           const std::vector<int>& nverts,
                                           const std::vector<int>& ids,
                                           const std::vector<size_t>& first_corner) {
  PrimitiveVariables<double> out;
  out.mask = vars.mask();
  BezierPatch<double>* targets[3] = {&out.Cs, &out.N, &out.st};
  const MeshVariable* sources[3] = {&vars.Cs, &vars.N, &vars.st};
  for (int v = 0; v < 3; ++v) {
    if (!sources[v]->given) continue;
    const auto at = std::find(smooth.begin(), smooth.end(), sources[v]);
    if (at != smooth.end()) {
      *targets[v] = sp.channels[size_t(at - smooth.begin())];
      continue;
    }
    // Bilinear over the patch (Ptex places are axis-aligned pieces of a face or sub-face).
    Vec3<double> c[4];
    for (int k = 0; k < 4; ++k)
      c[k] = face_value(*sources[v], sp, double(k & 1), double(k >> 1), nverts, ids, first_corner);
    *targets[v] = bilinear_to_bezier(c);
  }
  return out;
}

void subdivision_mesh(Parser& p, const Request& r) {
  ArgReader a(r);
  const Value* scheme_at = a.peek();
  const std::string scheme = a.string("subdivision scheme");
  const std::vector<int> nverts = read_integers(r, a, "vertices per face", 3);
  const Value* ids_at = a.peek();
  const std::vector<int> ids = read_integers(r, a, "vertex indices", 0);
  if (ids.size() != sum_of(nverts))
    fail_at(r, ids_at ? *ids_at : *scheme_at,
            "expected " + plural(sum_of(nverts), "vertex index", "vertex indices") +
                " (the sum of the vertex counts per face), got " + std::to_string(ids.size()));
  const Tags tags = read_tags(r, a);
  const std::vector<Param> params = a.params();
  p.check_params(r, params, kKnownParams);
  SubdivisionMeshInput m;
  m.points =
      read_points(p, r, params, 0, "a subdivision mesh", "vertex", "the vertices are divided by w");
  check_indices(r, *ids_at, ids, m.points.size());
  const MeshVariables vars =
      read_variables(p, r, params, ClassSizes{nverts.size(), m.points.size(), ids.size()});
  const std::vector<const MeshVariable*> smooth = vertex_class(vars);
  for (const MeshVariable* var : smooth) m.vertex_channels.push_back(items(*var));
  m.face_sizes = nverts;
  m.face_vertices = ids;
  apply_tags(p, r, tags, m);
  if (scheme != "catmull-clark") {
    p.count_skipped_request(r);
    p.warn_once(r, "SubdivisionMesh scheme " + scheme,
                "SubdivisionMesh scheme \"" + scheme +
                    "\" is not supported (only \"catmull-clark\"): the mesh is skipped");
    return;
  }
  if (!p.in_world_or_warn(r)) return;
  SubdivisionResult s;
  try {
    s = subdivision_patches(m, refinement_level(p), p.attributes.subdivision_tolerance,
                            p.options.max_subdivision_patches);
  } catch (const std::exception& e) {
    fail_at(r, std::string("SubdivisionMesh: ") + e.what());
  }
  if (p.in_motion() && p.motion_subdivision_level == kAutoLevel)
    p.motion_subdivision_level = s.level;
  report(p, r, s);
  if (!vars.any()) {
    for (const SubdivisionPatch& sp : s.patches) p.add_patch(r, sp.patch, 0, 1, 0, 1);
    return;
  }
  const std::vector<size_t> first_corner = face_corner_offsets(nverts);
  for (const SubdivisionPatch& sp : s.patches) {
    const PrimitiveVariables<double> pv =
        patch_variables(vars, smooth, sp, nverts, ids, first_corner);
    p.add_patch(r, sp.patch, 0, 1, 0, 1, &pv);
  }
}

}  // namespace

void add_subdivision_handlers(HandlerTable& t) {
  t["SubdivisionMesh"] = subdivision_mesh;
}

}  // namespace reyes::rib
