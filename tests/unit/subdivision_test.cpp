// SubdivisionMesh -> bicubic Bezier patches (reference/scene/rib/subdivision_patches.h) against
// OpenSubdiv's own answers, not the converter's: the limit surface of the base mesh evaluated by
// Bfr (built here from the test mesh, at its deepest approximation), the exact limit positions of
// refined vertices (Far::PrimvarRefiner::Limit, limit masks), and the closed-form B-spline basis.
// Plus the property crack-free dicing needs: patches that share a boundary share its control
// points bit for bit.
#include <gtest/gtest.h>
#include <opensubdiv/far/primvarRefiner.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>

#include "subdivision_reference.h"

namespace {

using namespace OpenSubdiv;
using reyes::BezierPatch;
using reyes::Vec3;
using reyes::rib::SubdivisionMeshInput;
using reyes::rib::SubdivisionResult;
using subdiv_test::TestMesh;

double dist(const Vec3<double>& a, const Vec3<double>& b) {
  const Vec3<double> d = a - b;
  return std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
}

Vec3<double> eval(const BezierPatch<double>& b, double s, double t) {
  double ws[4], wt[4];
  reyes::bernstein3(s, ws);
  reyes::bernstein3(t, wt);
  Vec3<double> p;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) p += (ws[i] * wt[j]) * b.at(j, i);
  return p;
}

class Subdivision : public ::testing::TestWithParam<TestMesh> {};

// Every patch against Bfr's limit surface of the base mesh, on a 10 x 10 grid that avoids the
// converter's own fit samples: exact patches to rounding, fitted ones within twice their mesh's
// measured fit error (it is sampled, so between samples the error may be somewhat larger).
TEST_P(Subdivision, PatchesLieOnTheLimitSurfaceOfTheBaseMesh) {
  const TestMesh& tm = GetParam();
  const SubdivisionResult r = reyes::rib::subdivision_patches(tm.mesh);
  const subdiv_test::LimitReference ref(tm.mesh);
  ASSERT_FALSE(r.patches.empty());
  const double exact_tol = 1e-12 * r.diagonal, fit_tol = 2 * r.fit_error + exact_tol;
  double worst_exact = 0, worst_fit = 0;
  for (const auto& sp : r.patches)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i) {
        const double s = (i + 0.5) / 10, t = (j + 0.5) / 10;
        Vec3<double> L;
        ASSERT_TRUE(ref.limit(sp.place, s, t, L))
            << tm.name << ": a patch on base face " << sp.place.base_face << ", which has no limit";
        const double e = dist(eval(sp.patch, s, t), L);
        (sp.exact ? worst_exact : worst_fit) = std::max(sp.exact ? worst_exact : worst_fit, e);
        EXPECT_LE(e, sp.exact ? exact_tol : fit_tol)
            << tm.name << " base face " << sp.place.base_face << " (" << s << ", " << t << ")";
      }
  // The tolerance is met, or the level is the largest the automatic choice tries (lathe8's
  // valence-8 vertices and sheet_edge_only's smooth corners converge slowly: reported).
  EXPECT_TRUE(r.met_tolerance || r.level == reyes::rib::kMaxSubdivisionLevel)
      << tm.name << " fit error " << r.fit_error;
  RecordProperty("level", r.level);
  RecordProperty("patches", std::to_string(r.patches.size()) + " (" + std::to_string(r.exact) +
                                " exact, " + std::to_string(r.fitted) + " fitted)");
  RecordProperty("worst_exact_over_diagonal", std::to_string(worst_exact / r.diagonal));
  RecordProperty("worst_fitted_over_fit_tolerance", std::to_string(worst_fit / fit_tol));
}

struct LimitPoint {
  double p[3];
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const LimitPoint& s, double w) {
    for (int i = 0; i < 3; ++i) p[i] += w * s.p[i];
  }
};

// Each patch corner is the exact limit position (Far's limit masks) of a vertex of the mesh
// refined as many times as the converter did. Far's masks are exact at smooth interior
// vertices only: at the end of a sharp crease (a dart) or a semi-sharp vertex not yet refined
// past its sharpness they are not (on cube_creases a dart's mask is 1.7e-3 off at level 4, and
// moves at every level), so meshes with creases, corners or boundaries are left to the Bfr test.
TEST_P(Subdivision, CornersAreExactLimitPositions) {
  const TestMesh& tm = GetParam();
  const SubdivisionMeshInput& m = tm.mesh;
  if (!m.crease_sharpness.empty() || !m.corners.empty() || !tm.closed)
    GTEST_SKIP() << "Far's limit masks are not exact next to sharp features or boundaries";
  const SubdivisionResult r = reyes::rib::subdivision_patches(tm.mesh);
  subdiv_test::LimitReference ref(tm.mesh);
  Far::TopologyRefiner& refiner = ref.refiner();
  std::vector<LimitPoint> pts(tm.mesh.points.size());
  for (size_t i = 0; i < pts.size(); ++i)
    pts[i] = {{tm.mesh.points[i].x, tm.mesh.points[i].y, tm.mesh.points[i].z}};
  if (r.level > 0) {
    Far::TopologyRefiner::UniformOptions o(r.level);
    o.fullTopologyInLastLevel = true;
    refiner.RefineUniform(o);
    Far::PrimvarRefinerReal<double> pr(refiner);
    for (int l = 1; l <= r.level; ++l) {
      std::vector<LimitPoint> next(size_t(refiner.GetLevel(l).GetNumVertices()));
      pr.Interpolate(l, pts, next);
      pts = std::move(next);
    }
  }
  std::vector<LimitPoint> limits(pts.size());
  Far::PrimvarRefinerReal<double>(refiner).Limit(pts, limits);
  std::multimap<double, Vec3<double>> by_x;  // the limit points, searched by x
  for (const LimitPoint& l : limits) by_x.emplace(l.p[0], Vec3<double>{l.p[0], l.p[1], l.p[2]});
  const double tol = 1e-12 * r.diagonal;
  for (const auto& sp : r.patches)
    for (const auto& [row, col] : {std::pair(0, 0), {0, 3}, {3, 3}, {3, 0}}) {
      const Vec3<double> c = sp.patch.at(row, col);
      double nearest = 1e300;
      for (auto it = by_x.lower_bound(c.x - tol); it != by_x.end() && it->first <= c.x + tol; ++it)
        nearest = std::min(nearest, dist(c, it->second));
      EXPECT_LE(nearest, tol) << tm.name << ": a corner on base face " << sp.place.base_face
                              << " is no refined vertex's limit position";
    }
}

// Two patches that meet along an edge have the same four boundary control points (in one
// order or the other), bit for bit.
TEST_P(Subdivision, SharedBoundariesAreBitIdentical) {
  const TestMesh& tm = GetParam();
  const SubdivisionResult r = reyes::rib::subdivision_patches(tm.mesh);
  static const int kEdge[4][4][2] = {{{0, 0}, {0, 1}, {0, 2}, {0, 3}},
                                     {{0, 3}, {1, 3}, {2, 3}, {3, 3}},
                                     {{3, 3}, {3, 2}, {3, 1}, {3, 0}},
                                     {{3, 0}, {2, 0}, {1, 0}, {0, 0}}};
  // Edges keyed by their rounded midpoint: two boundaries within 1e-9 of each other are one.
  std::map<std::tuple<long, long, long>, std::vector<std::array<Vec3<double>, 4>>> edges;
  const double q = 1e-7 * r.diagonal;
  for (const auto& sp : r.patches)
    for (const auto& e : kEdge) {
      std::array<Vec3<double>, 4> cp;
      for (int k = 0; k < 4; ++k) cp[size_t(k)] = sp.patch.at(e[k][0], e[k][1]);
      const Vec3<double> mid = 0.5 * (cp[1] + cp[2]);
      edges[{std::lround(mid.x / q), std::lround(mid.y / q), std::lround(mid.z / q)}].push_back(cp);
    }
  size_t shared = 0;
  for (const auto& [key, list] : edges) {
    for (size_t a = 1; a < list.size(); ++a) {
      const auto& x = list[0];
      const auto& y = list[a];
      const bool same = x[0] == y[0] && x[1] == y[1] && x[2] == y[2] && x[3] == y[3];
      const bool reversed = x[0] == y[3] && x[1] == y[2] && x[2] == y[1] && x[3] == y[0];
      EXPECT_TRUE(same || reversed) << tm.name << ": a shared boundary differs in its bits";
      ++shared;
    }
  }
  EXPECT_GT(shared, r.patches.size()) << tm.name;
}

INSTANTIATE_TEST_SUITE_P(Meshes, Subdivision, ::testing::ValuesIn(subdiv_test::test_meshes()),
                         [](const auto& info) { return info.param.name; });

// The closed-form uniform cubic B-spline basis.
void bspline_basis(double t, double w[4]) {
  const double s = 1 - t;
  w[0] = s * s * s / 6;
  w[1] = (3 * t * t * t - 6 * t * t + 4) / 6;
  w[2] = (-3 * t * t * t + 3 * t * t + 3 * t + 1) / 6;
  w[3] = t * t * t / 6;
}

TEST(SubdivisionBezier, BsplineToBezierIsExact) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2, 2);
  Vec3<double> cv[16];
  for (auto& c : cv) c = {u(rng), u(rng), u(rng)};
  const BezierPatch<double> b = reyes::rib::bspline_to_bezier(cv);
  for (int j = 0; j <= 8; ++j)
    for (int i = 0; i <= 8; ++i) {
      double ws[4], wt[4];
      bspline_basis(i / 8.0, ws);
      bspline_basis(j / 8.0, wt);
      Vec3<double> p;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) p += (ws[c] * wt[r]) * cv[r * 4 + c];
      EXPECT_LE(dist(eval(b, i / 8.0, j / 8.0), p), 1e-14);
    }
}

TEST(SubdivisionBezier, ARegularMeshIsExactAtLevelZero) {
  const SubdivisionResult r = reyes::rib::subdivision_patches(subdiv_test::torus(8, 6));
  EXPECT_EQ(r.level, 0);
  EXPECT_EQ(r.patches.size(), 48u);
  EXPECT_EQ(r.exact, 48u);
  EXPECT_EQ(r.fitted, 0u);
}

TEST(SubdivisionBezier, HolesAndUninterpolatedBoundariesHaveNoPatches) {
  SubdivisionMeshInput m = subdiv_test::sheet(4);
  m.holes = {5};
  m.boundary = reyes::rib::BoundaryInterpolation::kEdgeAndCorner;
  const SubdivisionResult with_boundary = reyes::rib::subdivision_patches(m, 1);
  EXPECT_EQ(with_boundary.patches.size(), 15u * 4);  // 16 faces less the hole, 4 each
  for (const auto& sp : with_boundary.patches) EXPECT_NE(sp.place.base_face, 5);
  m.boundary = reyes::rib::BoundaryInterpolation::kNone;
  const SubdivisionResult without = reyes::rib::subdivision_patches(m, 1);
  // Only faces away from the boundary have a limit surface: the inner 2 x 2, less the hole.
  EXPECT_EQ(without.patches.size(), 3u * 4);
}

TEST(SubdivisionBezier, TheLevelIsTheSmallestThatMeetsTheTolerance) {
  const SubdivisionMeshInput m = subdiv_test::cube();
  const SubdivisionResult r = reyes::rib::subdivision_patches(m);
  ASSERT_TRUE(r.met_tolerance);
  ASSERT_GT(r.level, 0);
  const SubdivisionResult coarser = reyes::rib::subdivision_patches(m, r.level - 1);
  EXPECT_GT(coarser.fit_error, reyes::rib::kSubdivisionTolerance * coarser.diagonal);
  EXPECT_EQ(r.patches.size(), size_t(6) << (2 * r.level));
}

TEST(SubdivisionBezier, ALevelOverThePatchLimitIsLowered) {
  // The cube at level 3 would be 384 patches; under a limit of 100, level 2 (96) is the most.
  const SubdivisionResult r = reyes::rib::subdivision_patches(subdiv_test::cube(), 3, 5e-4, 100);
  EXPECT_EQ(r.level, 2);
  EXPECT_EQ(r.patches.size(), 96u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("would make 384 patches"), std::string::npos) << r.warnings[0];
  // The automatic choice stops below the limit too (the cube's tolerance needs level 2).
  EXPECT_EQ(
      reyes::rib::subdivision_patches(subdiv_test::cube(), reyes::rib::kAutoLevel, 1e-6, 30).level,
      1);
}

// OpenSubdiv 3.5's Bfr corrupts memory building the surface next to an interior vertex of
// valence 2 on an infinitely sharp edge (valgrind: an invalid write in
// PatchBuilder::gatherIrregularSourcePoints); those faces are skipped and reported.
TEST(SubdivisionBezier, FacesBfrCannotEvaluateAreSkippedWithAWarning) {
  SubdivisionMeshInput m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  m.face_sizes = {3, 3};
  m.face_vertices = {0, 1, 2, 0, 2, 1};  // a pillow: every vertex has valence 2
  m.crease_edges = {0, 1, 1, 2};
  m.crease_sharpness = {10, 10};
  const SubdivisionResult r = reyes::rib::subdivision_patches(m, 1);
  EXPECT_EQ(r.faces_skipped, 6u);
  EXPECT_TRUE(r.patches.empty());
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("valence 2"), std::string::npos) << r.warnings[0];
  m.crease_sharpness = {2, 2};  // semi-sharp: evaluated
  EXPECT_EQ(reyes::rib::subdivision_patches(m, 1).faces_skipped, 0u);
}

TEST(SubdivisionBezier, RefusedTopologyIsAnError) {
  SubdivisionMeshInput m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  m.face_sizes = {3};
  m.face_vertices = {0, 1, 7};  // no vertex 7
  EXPECT_THROW(reyes::rib::subdivision_patches(m), std::runtime_error);
}

}  // namespace
