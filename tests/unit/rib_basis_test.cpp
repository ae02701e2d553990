// RIB parser: basis conversion of Patch and PatchMesh to bicubic Bezier, against direct
// evaluation with the published RenderMan basis matrices.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "reyes/core/bezier.h"
#include "rib_test_helpers.h"

namespace {

using namespace rib_test;

// --- basis conversion ------------------------------------------------------------------------

struct MeshCase {
  const char* basis_name;  // as written in the RIB, or nullptr for an explicit matrix
  const double* matrix;
  int step, nu, nv, expected_u, expected_v;
};

// Prints the case by name (the default prints its bytes, pointers included, which would make
// CTest's test names change from run to run).
void PrintTo(const MeshCase& c, std::ostream* os) {
  *os << (c.basis_name ? c.basis_name : "explicit matrix") << " step " << c.step;
}

class BasisConversion : public ::testing::TestWithParam<MeshCase> {};

TEST_P(BasisConversion, PatchMeshMatchesDirectEvaluation) {
  const MeshCase& c = GetParam();
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> coord(-2, 2), unit(0, 1);
  std::vector<Vec3<double>> pts(c.nu * c.nv);
  std::ostringstream rib;
  rib.precision(17);
  std::string b = c.basis_name ? std::string("\"") + c.basis_name + "\"" : matrix_text(c.matrix);
  rib << "WorldBegin\nBasis " << b << " " << c.step << " " << b << " " << c.step << "\n";
  rib << "PatchMesh \"bicubic\" " << c.nu << " \"nonperiodic\" " << c.nv
      << " \"nonperiodic\" \"P\" [";
  for (auto& p : pts) {
    p = Vec3<double>(coord(rng), coord(rng), coord(rng));
    rib << p.x << " " << p.y << " " << p.z << " ";
  }
  rib << "]\nWorldEnd\n";
  Scene s = parse(rib.str());
  ASSERT_TRUE(s.warnings.empty()) << s.warnings[0];
  ASSERT_EQ(s.primitives.size(), size_t(c.expected_u * c.expected_v));
  for (int j = 0; j < c.expected_v; ++j) {
    for (int i = 0; i < c.expected_u; ++i) {
      const Primitive& prim = s.primitives[j * c.expected_u + i];
      EXPECT_FLOAT_EQ(prim.u_range[0], float(i) / c.expected_u);
      EXPECT_FLOAT_EQ(prim.u_range[1], float(i + 1) / c.expected_u);
      EXPECT_FLOAT_EQ(prim.v_range[0], float(j) / c.expected_v);
      for (int trial = 0; trial < 20; ++trial) {
        double u = unit(rng), v = unit(rng);
        double wu[4], wv[4];
        basis_weights(c.matrix, u, wu);
        basis_weights(c.matrix, v, wv);
        Vec3<double> direct;
        for (int r = 0; r < 4; ++r)
          for (int col = 0; col < 4; ++col)
            direct += pts[(j * c.step + r) * c.nu + i * c.step + col] * (wv[r] * wu[col]);
        expect_near(reyes::evaluate_patch(prim.patch, u, v).P, direct, 1e-12);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    RibParser, BasisConversion,
    ::testing::Values(MeshCase{"b-spline", kBSpline, 1, 6, 5, 3, 2},
                      MeshCase{"catmull-rom", kCatmullRom, 1, 5, 4, 2, 1},
                      MeshCase{"hermite", kHermite, 2, 6, 4, 2, 1},
                      MeshCase{"power", kPower, 4, 8, 4, 2, 1},
                      MeshCase{"bezier", kBezier, 3, 7, 4, 2, 1},
                      MeshCase{nullptr, kBSpline, 1, 5, 5, 2, 2},
                      MeshCase{nullptr, kCatmullRom, 2, 6, 4, 2, 1}),
    // Stable, readable test names (the default prints the struct's bytes, pointers included).
    [](const ::testing::TestParamInfo<MeshCase>& info) {
      std::string name = info.param.basis_name ? info.param.basis_name : "explicit_matrix";
      for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return name + "_step" + std::to_string(info.param.step) + "_" + std::to_string(info.index);
    });

TEST(RibParser, BSplineMeshCellsShareEdgesExactly) {
  Scene s = reyes::parse_rib_file(fixture("bspline_mesh.rib"));
  ASSERT_EQ(s.primitives.size(), 9u);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 2; ++i)
      for (int r = 0; r < 4; ++r)
        EXPECT_TRUE(s.primitives[j * 3 + i].patch.at(r, 3) ==
                    s.primitives[j * 3 + i + 1].patch.at(r, 0));
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 4; ++c)
        EXPECT_TRUE(s.primitives[j * 3 + i].patch.at(3, c) ==
                    s.primitives[(j + 1) * 3 + i].patch.at(0, c));
}

TEST(RibParser, SinglePatchUsesTheCurrentBasis) {
  std::ostringstream rib;
  rib << "WorldBegin\nBasis \"b-spline\" 1 \"b-spline\" 1\nPatch \"bicubic\" \"P\" [";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) rib << c << " " << r << " " << (r * c) % 3 << " ";
  rib << "]\nWorldEnd\n";
  Scene s = parse(rib.str());
  ASSERT_EQ(s.primitives.size(), 1u);
  // A uniform b-spline of collinear equally spaced points runs from point 1 to point 2.
  EXPECT_NEAR(s.primitives[0].patch.at(0, 0).x, 1, 1e-15);
  EXPECT_NEAR(s.primitives[0].patch.at(0, 3).x, 2, 1e-15);
  EXPECT_NEAR(s.primitives[0].patch.at(3, 0).y, 2, 1e-15);
}

TEST(RibParser, BilinearIsExactlyElevated) {
  Vec3<double> c[4] = {{0.3, -1, 2}, {2, 0.1, 2.5}, {-0.5, 1.7, 3}, {1.9, 2.2, 1}};
  std::ostringstream rib;
  rib.precision(17);
  rib << "WorldBegin\nPatch \"bilinear\" \"P\" [";
  for (auto& p : c) rib << p.x << " " << p.y << " " << p.z << " ";
  rib << "]\nWorldEnd\n";
  Scene s = parse(rib.str());
  ASSERT_EQ(s.primitives.size(), 1u);
  const BezierPatch<double>& p = s.primitives[0].patch;
  EXPECT_TRUE(p.at(0, 0) == c[0]);
  EXPECT_TRUE(p.at(0, 3) == c[1]);
  EXPECT_TRUE(p.at(3, 0) == c[2]);
  EXPECT_TRUE(p.at(3, 3) == c[3]);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int i = 0; i < 100; ++i) {
    double u = unit(rng), v = unit(rng);
    Vec3<double> expected = (c[0] * (1 - u) + c[1] * u) * (1 - v) + (c[2] * (1 - u) + c[3] * u) * v;
    expect_near(reyes::evaluate_patch(p, u, v).P, expected, 1e-14);
  }
}

TEST(RibParser, PatchMeshWrapCounts) {
  auto count = [](const std::string& basis, const std::string& mesh, int n) {
    std::string pts = " \"P\" [";
    for (int i = 0; i < n * 3; ++i) pts += std::to_string(i % 7) + " ";
    return parse("WorldBegin\n" + basis + "\nPatchMesh " + mesh + pts + "]\nWorldEnd\n")
        .primitives.size();
  };
  EXPECT_EQ(count("Basis \"b-spline\" 1 \"b-spline\" 1",
                  "\"bicubic\" 5 \"periodic\" 4 \"nonperiodic\"", 20),
            5u);
  EXPECT_EQ(
      count("Basis \"b-spline\" 1 \"b-spline\" 1", "\"bicubic\" 5 \"periodic\" 4 \"periodic\"", 20),
      20u);
  EXPECT_EQ(count("", "\"bicubic\" 6 \"periodic\" 4 \"nonperiodic\"", 24), 2u);  // bezier step 3
  EXPECT_EQ(count("", "\"bicubic\" 7 \"nonperiodic\" 10 \"nonperiodic\"", 70), 6u);
  EXPECT_EQ(count("", "\"bilinear\" 4 \"periodic\" 3 \"nonperiodic\"", 12), 8u);
  EXPECT_EQ(count("", "\"bilinear\" 4 \"nonperiodic\" 3 \"periodic\"", 12), 9u);
  // A periodic b-spline mesh closes: the last cell's u = 1 edge is the first cell's u = 0 edge.
  std::string pts;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 5; ++i)
      pts += std::to_string(std::cos(i * 1.2566370614359172)) + " " +
             std::to_string(std::sin(i * 1.2566370614359172)) + " " + std::to_string(j) + " ";
  Scene s = parse(
      "WorldBegin\nBasis \"b-spline\" 1 \"b-spline\" 1\nPatchMesh \"bicubic\" 5 "
      "\"periodic\" 4 \"nonperiodic\" \"P\" [" +
      pts + "]\nWorldEnd\n");
  ASSERT_EQ(s.primitives.size(), 5u);
  for (int r = 0; r < 4; ++r)
    EXPECT_TRUE(s.primitives[4].patch.at(r, 3) == s.primitives[0].patch.at(r, 0));
}

TEST(RibParser, RationalPatchesWarn) {
  Scene s = parse(
      "WorldBegin\nPatch \"bilinear\" \"Pw\" [0 0 0 1  2 0 0 2  0 1 0 1  1 1 0 1]\n"
      "WorldEnd\n");
  ASSERT_EQ(s.primitives.size(), 1u);
  EXPECT_EQ(s.primitives[0].patch.at(0, 3).x, 1);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_TRUE(contains(s.warnings[0], "rational")) << s.warnings[0];
}

}  // namespace
