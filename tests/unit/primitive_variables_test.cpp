// Primitive variables (Cs, N, st) from the RIB reader to Shade, against properties that hold
// whatever the conversion does inside: a variable that is an affine function of the object-space
// position stays that function of the position everywhere on a polygon (linear on triangles,
// bilinear on quads, as the positions) and on a subdivision surface (Catmull-Clark is affine
// invariant); a transformed normal stays perpendicular to the transformed surface; facevarying
// values stay on their own face; varying values on a subdivision mesh match OpenSubdiv Far's own
// varying interpolation at the refined vertices.
#include "reyes/core/primitive_variables.h"

#include <gtest/gtest.h>
#include <opensubdiv/far/primvarRefiner.h>

#include <cmath>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "rib_test_helpers.h"
#include "subdivision_meshes.h"
#include "subdivision_reference.h"

namespace {

using namespace rib_test;
using reyes::kVariableCs;
using reyes::kVariableN;
using reyes::kVariableSt;
using reyes::patch_position;
using reyes::PrimitiveVariables;
using V = Vec3<double>;

// Translate 0.5 -0.25 4, Scale 2 1 0.5 (camera = world: no camera transform): its inverse.
const std::string kTransform = "Translate 0.5 -0.25 4\nScale 2 1 0.5\n";
V to_object(const V& c) {
  return V((c.x - 0.5) / 2, c.y + 0.25, (c.z - 4) * 2);
}

// An affine colour field of object-space positions, with mixed coefficients.
V field(const V& p) {
  return V(0.3 * p.x - 0.2 * p.y + 0.1 * p.z + 0.5, 0.15 * p.x + 0.4 * p.y - 0.05 * p.z + 0.25,
           -0.1 * p.x + 0.05 * p.y + 0.35 * p.z + 0.6);
}

std::string numbers(const std::vector<V>& values, int width = 3) {
  std::ostringstream s;
  s.precision(17);
  s << "[";
  for (const V& v : values) {
    s << v.x << " " << v.y << " ";
    if (width == 3) s << v.z << " ";
  }
  s << "]";
  return s.str();
}

Scene parse_world(const std::string& text) {
  return parse(text + "WorldEnd\n");
}

V unit(const V& v) {
  return v * (1 / reyes::length(v));
}

// Every primitive's Cs (and st, the field's x and y) equals the field at its position, at a
// grid of parameters inside and on its boundary.
void expect_field_everywhere(const Scene& s, double tolerance, uint32_t mask = kVariableCs) {
  ASSERT_FALSE(s.primitives.empty());
  for (size_t k = 0; k < s.primitives.size(); ++k) {
    const Primitive& prim = s.primitives[k];
    ASSERT_GE(prim.variables, 0) << "primitive " << k;
    const PrimitiveVariables<double>& pv = s.variables[size_t(prim.variables)];
    ASSERT_EQ(pv.mask, mask);
    for (int j = 0; j <= 8; ++j)
      for (int i = 0; i <= 8; ++i) {
        const double u = i / 8.0, v = j / 8.0;
        const V expected = field(to_object(patch_position(prim.patch, u, v)));
        if (mask & kVariableCs) {
          const V Cs = patch_position(pv.Cs, u, v);
          EXPECT_NEAR(Cs.x, expected.x, tolerance) << "primitive " << k << " at " << u << "," << v;
          EXPECT_NEAR(Cs.y, expected.y, tolerance) << "primitive " << k << " at " << u << "," << v;
          EXPECT_NEAR(Cs.z, expected.z, tolerance) << "primitive " << k << " at " << u << "," << v;
        }
        if (mask & kVariableSt) {
          const V st = patch_position(pv.st, u, v);
          EXPECT_NEAR(st.x, expected.x, tolerance) << "primitive " << k;
          EXPECT_NEAR(st.y, expected.y, tolerance) << "primitive " << k;
          EXPECT_EQ(st.z, 0.0);
        }
      }
  }
}

// A triangle, a planar convex quad that is not a parallelogram, a concave polygon (ear-clipped)
// and a polygon with a hole, tilted out of their plane.
const std::vector<V> kTriangle = {{0, 0, 0.1}, {1, 0.1, 0.3}, {0.3, 0.9, 0.2}};
const std::vector<V> kQuad = {{0, 0, 0}, {1.2, 0, 0.24}, {1, 1, 0.4}, {0.1, 0.8, 0.18}};
const std::vector<V> kConcave = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0.4}, {1, 0.7, 0.2}, {0, 2, 0.2}};

TEST(PrimitiveVariables, PolygonColoursAreTheAffineFieldOfTheirPositions) {
  for (const std::vector<V>* poly : {&kTriangle, &kQuad, &kConcave}) {
    std::vector<V> Cs;
    for (const V& p : *poly) Cs.push_back(field(p));
    for (const char* cls : {"", "vertex ", "facevarying "}) {
      const Scene s = parse_world(kWorld + kTransform + "Polygon \"P\" " + numbers(*poly) + " \"" +
                                  cls + "color Cs\" " + numbers(Cs) + "\n");
      SCOPED_TRACE(std::string(cls) + std::to_string(poly->size()) + " vertices");
      expect_field_everywhere(s, 1e-12);
    }
  }
}

TEST(PrimitiveVariables, GeneralPolygonWithAHoleAndSeparateSAndT) {
  const std::vector<V> outer = {{0, 0, 0}, {3, 0, 0.3}, {3, 3, 0.9}, {0, 3, 0.6}};
  const std::vector<V> hole = {{1, 1, 0.3}, {1, 2, 0.5}, {2, 2, 0.6}, {2, 1, 0.4}};
  std::vector<V> all = outer;
  all.insert(all.end(), hole.begin(), hole.end());
  std::ostringstream s_values, t_values;
  s_values.precision(17), t_values.precision(17);
  for (const V& p : all) s_values << field(p).x << " ", t_values << field(p).y << " ";
  const Scene s = parse_world(kWorld + kTransform + "GeneralPolygon [4 4] \"P\" " + numbers(all) +
                              " \"s\" [" + s_values.str() + "] \"t\" [" + t_values.str() + "]\n");
  EXPECT_GT(s.primitives.size(), 2u) << "triangulated around the hole";
  expect_field_everywhere(s, 1e-12, kVariableSt);
}

TEST(PrimitiveVariables, MeshFacevaryingValuesStayOnTheirFace) {
  // Two quads sharing the edge 1-4; the left face's corners red, the right's green, a uniform
  // st per face, a constant N.
  const Scene s = parse_world(
      kWorld +
      "PointsPolygons [4 4] [0 1 4 3  1 2 5 4] \"P\" [0 0 1  1 0 1  2 0 1  0 1 1  1 1 1  2 1 1]\n"
      "  \"facevarying color Cs\" [1 0 0 1 0 0 1 0 0 1 0 0  0 1 0 0 1 0 0 1 0 0 1 0]\n"
      "  \"uniform float[2] st\" [0.25 0.5  0.75 0.5] \"constant normal N\" [0 0 -1]\n");
  ASSERT_EQ(s.primitives.size(), 2u);
  const V colour[2] = {V(1, 0, 0), V(0, 1, 0)};
  const double st_s[2] = {0.25, 0.75};
  for (int f = 0; f < 2; ++f) {
    const PrimitiveVariables<double>& pv = s.variables[size_t(s.primitives[size_t(f)].variables)];
    EXPECT_EQ(pv.mask, kVariableCs | kVariableN | kVariableSt);
    for (const V& c : pv.Cs.p) expect_near(c, colour[f]);
    for (const V& c : pv.st.p) expect_near(c, V(st_s[f], 0.5, 0));
    for (const V& c : pv.N.p) expect_near(c, V(0, 0, -1));
  }
}

TEST(PrimitiveVariables, NormalsStayPerpendicularToTheTransformedSurface) {
  // A plane z = 0.3 x + 0.2 y with its normal (-0.3, -0.2, 1) at every vertex, under a rotation,
  // a non-uniform scale and a shear: the camera-space N must be perpendicular to the
  // camera-space surface (a normal transformed as a point would not be).
  const std::vector<V> quad = {{0, 0, 0}, {1, 0, 0.3}, {1, 1, 0.5}, {0, 1, 0.2}};
  const std::vector<V> N(4, V(-0.3, -0.2, 1));
  const Scene s = parse_world(kWorld +
                              "Translate 0 0 5\nRotate 30 1 1 0\nScale 2 0.5 1.5\n"
                              "ConcatTransform [1 0 0 0  0.4 1 0 0  0 0 1 0  0 0 0 1]\n"
                              "Polygon \"P\" " +
                              numbers(quad) + " \"N\" " + numbers(N) + "\n");
  ASSERT_EQ(s.primitives.size(), 1u);
  const Primitive& prim = s.primitives[0];
  const PrimitiveVariables<double>& pv = s.variables[size_t(prim.variables)];
  for (double u : {0.0, 0.3, 1.0})
    for (double v : {0.0, 0.6, 1.0}) {
      const reyes::PatchSample<double> ps = reyes::evaluate_patch(prim.patch, u, v);
      const V n = unit(patch_position(pv.N, u, v));
      EXPECT_NEAR(reyes::dot(n, unit(ps.dPdu)), 0, 1e-12);
      EXPECT_NEAR(reyes::dot(n, unit(ps.dPdv)), 0, 1e-12);
      // and on the side the object-space normal was (the plane's N . (dPdu x dPdv) > 0)
      EXPECT_GT(reyes::dot(n, reyes::cross(ps.dPdu, ps.dPdv)), 0);
    }
}

// A one-request scene whose request fails at `token`, with `message`.
void expect_error_at(const std::string& request, const std::string& token,
                     const std::string& message) {
  expect_error(kWorld + request + "\n", 2, int(request.find(token)) + 1, message);
}

TEST(PrimitiveVariables, SizesAreCheckedAndOsAndALoneSAreWarned) {
  expect_error_at("Polygon \"P\" [0 0 1 1 0 1 0 1 1] \"Cs\" [1 0 0 0 1 0]", "[1 0 0 0 1 0]",
                  "\"Cs\" (varying) needs 9 numbers (3 x 3), got 6");
  expect_error_at(
      "PointsPolygons [3 3] [0 1 2 2 1 3] \"P\" [0 0 1 1 0 1 0 1 1 1 1 1] "
      "\"facevarying float s\" [0 1 2 3]",
      "[0 1 2 3]", "\"s\" (facevarying) needs 6 numbers (6 x 1), got 4");
  expect_error_at("Polygon \"P\" [0 0 1 1 0 1 0 1 1] \"uniform color Cs\" [1 0 0 1]", "[1 0 0 1]",
                  "\"Cs\" (uniform) needs 3 numbers (1 x 3), got 4");
  const Scene s = parse_world(
      "WorldBegin\nPolygon \"P\" [0 0 1 1 0 1 0 1 1] \"Os\" [1 1 1 1 1 1 1 1 1] \"s\" [0 1 0]\n");
  ASSERT_EQ(s.primitives.size(), 1u);
  EXPECT_EQ(s.primitives[0].variables, -1) << "Os and a lone s make no variables";
  EXPECT_TRUE(s.variables.empty());
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_TRUE(contains(s.warnings[0], "\"Os\" is ignored: only opaque surfaces are rendered"))
      << s.warnings[0];
  EXPECT_TRUE(contains(s.warnings[1], "\"s\" and \"t\" are used together")) << s.warnings[1];
}

TEST(PrimitiveVariables, APrimitiveWithoutVariablesCarriesNone) {
  const Scene s = parse_world(kWorld + "Polygon \"P\" [0 0 1 1 0 1 0 1 1]\n" + kUnitBilinear);
  ASSERT_EQ(s.primitives.size(), 2u);
  for (const Primitive& p : s.primitives) EXPECT_EQ(p.variables, -1);
  EXPECT_TRUE(s.variables.empty());
}

TEST(PrimitiveVariables, AMovingPolygonKeepsItsFirstKeysVariables) {
  const Scene s = parse_world(
      "Shutter 0 1\nWorldBegin\nMotionBegin [0 1]\n"
      "Polygon \"P\" [0 0 1 1 0 1 0 1 1] \"Cs\" [1 0 0 0 1 0 0 0 1]\n"
      "Polygon \"P\" [0.5 0 1 1.5 0 1 0.5 1 1] \"Cs\" [0 0 0 0 0 0 0 0 0]\nMotionEnd\n");
  ASSERT_EQ(s.primitives.size(), 1u);
  ASSERT_EQ(s.primitives[0].motion_patches.size(), 2u);
  const PrimitiveVariables<double>& pv = s.variables[size_t(s.primitives[0].variables)];
  expect_near(patch_position(pv.Cs, 0.0, 0.0), V(1, 0, 0));
  expect_near(patch_position(pv.Cs, 1.0, 0.0), V(0, 1, 0));
}

// --- Subdivision meshes ---

std::string subdivision_rib(const subdiv_test::TestMesh& t, const std::string& variable) {
  return kWorld + kTransform + subdiv_test::to_rib(t.mesh) + " " + variable + "\n";
}

// "vertex" Cs = field(P): the limit colour is field(limit position) on every patch, exact or
// fitted (the fit is linear in the data, at the same parameters as the positions').
TEST(PrimitiveVariables, SubdivisionVertexColoursFollowTheLimitSurface) {
  for (const subdiv_test::TestMesh& t : subdiv_test::test_meshes()) {
    SCOPED_TRACE(t.name);
    std::vector<V> Cs;
    for (const V& p : t.mesh.points) Cs.push_back(field(p));
    const Scene s = parse_world(subdivision_rib(t, "\"vertex color Cs\" " + numbers(Cs)));
    expect_field_everywhere(s, 1e-9);
  }
}

// Far's varying interpolation of the base mesh to the renderer's level, at the refined vertices,
// and Far's limit positions of those vertices: each patch corner is the limit position of one
// refined vertex and must carry that vertex's varying value.
struct FarVarying {
  std::vector<V> limit_position, varying;
};

struct FarPoint {
  double p[3];
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const FarPoint& s, double w) {
    for (int i = 0; i < 3; ++i) p[i] += w * s.p[i];
  }
};

FarVarying far_varying(const reyes::rib::SubdivisionMeshInput& m, const std::vector<V>& values,
                       int level) {
  using namespace OpenSubdiv;
  subdiv_test::LimitReference reference(m);  // its Far refiner of the mesh, refined here
  Far::TopologyRefiner* r = &reference.refiner();
  Far::TopologyRefiner::UniformOptions options(level);
  options.fullTopologyInLastLevel = true;  // Limit needs the last level's full topology
  r->RefineUniform(options);
  std::vector<FarPoint> P(m.points.size()), C(values.size());
  for (size_t i = 0; i < P.size(); ++i)
    P[i] = {{m.points[i].x, m.points[i].y, m.points[i].z}},
    C[i] = {{values[i].x, values[i].y, values[i].z}};
  Far::PrimvarRefinerReal<double> refine(*r);
  for (int l = 1; l <= level; ++l) {
    std::vector<FarPoint> nP(size_t(r->GetLevel(l).GetNumVertices())), nC(nP.size());
    refine.Interpolate(l, P, nP);
    refine.InterpolateVarying(l, C, nC);
    P = std::move(nP), C = std::move(nC);
  }
  std::vector<FarPoint> limit(P.size());
  refine.Limit(P, limit);
  FarVarying out;
  for (size_t i = 0; i < P.size(); ++i) {
    out.limit_position.push_back(V(limit[i].p[0], limit[i].p[1], limit[i].p[2]));
    out.varying.push_back(V(C[i].p[0], C[i].p[1], C[i].p[2]));
  }
  return out;
}

TEST(PrimitiveVariables, SubdivisionVaryingColoursMatchFarsVaryingInterpolation) {
  // Closed smooth meshes (Far's limit masks are exact there), quads and other faces.
  for (const char* name : {"cube", "torus", "tetrahedron"}) {
    SCOPED_TRACE(name);
    subdiv_test::TestMesh t;
    for (const subdiv_test::TestMesh& m : subdiv_test::test_meshes())
      if (m.name == name) t = m;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> uniform(0, 1);
    std::vector<V> Cs(t.mesh.points.size());
    for (V& c : Cs) c = V(uniform(rng), uniform(rng), uniform(rng));
    // No transform: the patches are in the mesh's own space, as Far's limit positions.
    const Scene s =
        parse_world(kWorld + subdiv_test::to_rib(t.mesh) + " \"Cs\" " + numbers(Cs) + "\n");
    const FarVarying far = far_varying(t.mesh, Cs, s.subdivision.max_level);
    size_t matched = 0;
    for (const Primitive& prim : s.primitives) {
      const PrimitiveVariables<double>& pv = s.variables[size_t(prim.variables)];
      for (const auto& [u, v] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}}) {
        const V corner = patch_position(prim.patch, u, v);
        size_t nearest = 0;
        double best = 1e300;
        for (size_t i = 0; i < far.limit_position.size(); ++i) {
          const double d = reyes::length(far.limit_position[i] - corner);
          if (d < best) best = d, nearest = i;
        }
        ASSERT_LT(best, 1e-6) << "a patch corner that is no refined vertex's limit";
        expect_near(patch_position(pv.Cs, u, v), far.varying[nearest], 1e-12);
        ++matched;
      }
    }
    EXPECT_EQ(matched, 4 * s.primitives.size());
  }
}

TEST(PrimitiveVariables, SubdivisionFacevaryingAgreeingAcrossFacesIsVarying) {
  const subdiv_test::TestMesh t = subdiv_test::test_meshes()[0];  // the cube
  std::vector<V> Cs(t.mesh.points.size()), corners;
  for (size_t i = 0; i < Cs.size(); ++i) Cs[i] = V(0.1 * double(i), 0.5, 1 - 0.1 * double(i));
  for (int v : t.mesh.face_vertices) corners.push_back(Cs[size_t(v)]);
  const Scene varying = parse_world(subdivision_rib(t, "\"Cs\" " + numbers(Cs)));
  const Scene facevarying =
      parse_world(subdivision_rib(t, "\"facevarying color Cs\" " + numbers(corners)));
  ASSERT_EQ(varying.variables.size(), facevarying.variables.size());
  for (size_t k = 0; k < varying.variables.size(); ++k)
    for (int i = 0; i < 16; ++i)
      expect_near(varying.variables[k].Cs.p[i], facevarying.variables[k].Cs.p[i]);
}

TEST(PrimitiveVariables, SubdivisionFacevaryingPerFaceColoursStayOnTheirFace) {
  const subdiv_test::TestMesh t = subdiv_test::test_meshes()[0];  // the cube, 6 quads
  std::vector<V> corners;
  for (size_t f = 0; f < t.mesh.face_sizes.size(); ++f)
    for (int c = 0; c < t.mesh.face_sizes[f]; ++c) corners.push_back(V(double(f), 0, 0));
  const Scene s = parse_world(subdivision_rib(t, "\"facevarying color Cs\" " + numbers(corners)));
  std::map<double, size_t> patches_per_colour;
  for (const PrimitiveVariables<double>& pv : s.variables) {
    for (const V& c : pv.Cs.p) EXPECT_EQ(c.x, pv.Cs.p[0].x) << "a patch spans two faces";
    ++patches_per_colour[pv.Cs.p[0].x];
  }
  ASSERT_EQ(patches_per_colour.size(), 6u);
  for (const auto& [colour, n] : patches_per_colour) EXPECT_EQ(n, s.primitives.size() / 6);
}

}  // namespace
