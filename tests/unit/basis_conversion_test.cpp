// Basis conversion against the curves themselves: a PatchMesh (or Patch) in any pair of standard
// bases (bezier, b-spline, catmull-rom, hermite, power; by name or as an explicit matrix), any u
// and v steps, periodic or not, must give Bezier pieces that trace the original surface. The
// original is evaluated here directly from the RI spec's basis matrices and the control points
// ([t^3 t^2 t 1] M G per direction), the pieces by Bernstein polynomials (shading_reference.h),
// so neither side uses the parser's conversion tables or the renderer's Bezier code.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rib_test_helpers.h"
#include "shading_reference.h"

namespace {

using namespace rib_test;
using reyes::test::shading::dvec3;
using reyes::test::shading::RefPatch;

struct NamedBasis {
  const char* name;
  const double* matrix;
};
const NamedBasis kBases[] = {{"bezier", kBezier},
                             {"b-spline", kBSpline},
                             {"catmull-rom", kCatmullRom},
                             {"hermite", kHermite},
                             {"power", kPower}};

// Pieces of a mesh direction with n points, step s (the RI spec's counting rule).
int pieces(int n, int step, bool periodic) {
  return periodic ? n / step : (n - 4) / step + 1;
}

// The original surface of piece (i, j) at local (s, t): sum over the 4x4 window of control
// points starting at (i * ustep, j * vstep), wrapping when periodic, weighted by the basis
// functions [t^3 t^2 t 1] M of each direction.
dvec3 direct(const std::vector<dvec3>& pts, int nu, int nv, const double* mu, const double* mv,
             int ustep, int vstep, int i, int j, double s, double t) {
  double wu[4], wv[4];
  basis_weights(mu, s, wu);
  basis_weights(mv, t, wv);
  dvec3 p(0);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      p += pts[size_t(((j * vstep + r) % nv) * nu + (i * ustep + c) % nu)] * (wv[r] * wu[c]);
  return p;
}

RefPatch as_ref(const Primitive& prim) {
  RefPatch r;
  for (int k = 0; k < 16; ++k)
    r.p[size_t(k)] = dvec3(prim.patch.p[k].x, prim.patch.p[k].y, prim.patch.p[k].z);
  return r;
}

struct MeshCase {
  int ubasis, vbasis;  // into kBases
  int ustep, vstep;
  bool uperiodic, vperiodic;
  bool explicit_matrices;
};

// One direction of a mesh: its basis matrix (for the direct evaluation) and how the RIB
// file writes it (a name or a bracketed matrix).
struct Direction {
  const double* matrix;
  std::string text;
  int step;
  bool periodic;
};

void check_mesh(const Direction& u, const Direction& v, std::mt19937& rng);

// Builds the mesh, parses it and compares every piece at 25 parameters.
void check_mesh(const MeshCase& c, std::mt19937& rng) {
  const NamedBasis &bu = kBases[c.ubasis], &bv = kBases[c.vbasis];
  const auto text = [&c](const NamedBasis& b) {
    return c.explicit_matrices ? matrix_text(b.matrix) : "\"" + std::string(b.name) + "\"";
  };
  check_mesh({bu.matrix, text(bu), c.ustep, c.uperiodic},
             {bv.matrix, text(bv), c.vstep, c.vperiodic}, rng);
}

void check_mesh(const Direction& u, const Direction& v, std::mt19937& rng) {
  // Point counts that the counting rule accepts, with 2 or 3 pieces per direction.
  auto points_for = [](int step, bool periodic, int want) {
    return periodic ? std::max(3, want * step) : 4 + (want - 1) * step;
  };
  const int nu = points_for(u.step, u.periodic, 3), nv = points_for(v.step, v.periodic, 2);
  std::uniform_real_distribution<double> coord(-2, 2), unit(0, 1);
  std::vector<dvec3> pts(size_t(nu * nv));
  std::ostringstream rib;
  rib.precision(17);
  rib << "WorldBegin\nBasis " << u.text << " " << u.step << " " << v.text << " " << v.step << "\n"
      << "PatchMesh \"bicubic\" " << nu << (u.periodic ? " \"periodic\" " : " \"nonperiodic\" ")
      << nv << (v.periodic ? " \"periodic\"" : " \"nonperiodic\"") << " \"P\" [";
  for (dvec3& p : pts) {
    p = dvec3(coord(rng), coord(rng), coord(rng));
    rib << p.x << " " << p.y << " " << p.z << " ";
  }
  rib << "]\nWorldEnd\n";
  SCOPED_TRACE(rib.str().substr(0, 120));
  const Scene s = parse(rib.str());
  ASSERT_TRUE(s.warnings.empty()) << s.warnings[0];
  const int pu = pieces(nu, u.step, u.periodic), pv = pieces(nv, v.step, v.periodic);
  ASSERT_EQ(s.primitives.size(), size_t(pu * pv));
  for (int j = 0; j < pv; ++j)
    for (int i = 0; i < pu; ++i) {
      const Primitive& prim = s.primitives[size_t(j * pu + i)];
      // Each piece knows where it lies in the mesh's parameter space.
      EXPECT_DOUBLE_EQ(prim.u_range[0], float(i) / pu);
      EXPECT_DOUBLE_EQ(prim.u_range[1], float(i + 1) / pu);
      EXPECT_DOUBLE_EQ(prim.v_range[0], float(j) / pv);
      EXPECT_DOUBLE_EQ(prim.v_range[1], float(j + 1) / pv);
      const RefPatch bezier = as_ref(prim);
      for (int k = 0; k < 25; ++k) {
        const double su = k < 4 ? double(k & 1) : unit(rng),
                     tv = k < 4 ? double(k >> 1) : unit(rng);
        const dvec3 want = direct(pts, nu, nv, u.matrix, v.matrix, u.step, v.step, i, j, su, tv);
        const dvec3 got = bezier.position(su, tv);
        ASSERT_LT(glm::length(got - want), 1e-12 * std::max(1.0, glm::length(want)))
            << "piece " << i << "," << j << " at (" << su << ", " << tv << ")";
      }
    }
}

// Every ordered pair of bases, each with several steps, periodic and not, named and explicit.
TEST(BasisAgainstCurves, EveryBasisPairStepAndWrapTracesTheOriginalSurface) {
  std::mt19937 rng(20261215);
  int meshes = 0;
  for (int ub = 0; ub < 5; ++ub)
    for (int vb = 0; vb < 5; ++vb)
      for (int steps = 0; steps < 4; ++steps) {
        MeshCase c;
        c.ubasis = ub;
        c.vbasis = vb;
        c.ustep = 1 + steps;            // 1 2 3 4
        c.vstep = 1 + (steps + 2) % 4;  // 3 4 1 2: never the u step
        c.uperiodic = steps % 2 == 1;
        c.vperiodic = steps >= 2;
        c.explicit_matrices = (ub + vb + steps) % 3 == 0;
        check_mesh(c, rng);
        ++meshes;
      }
  EXPECT_EQ(meshes, 100);
}

// Matrices as other tools write them, to 6 significant digits: every named basis (the
// b-spline's sixths are then no longer the named matrix's bits, so the general conversion
// runs) and random matrices, in pairs, several steps, periodic and not. The direct evaluation
// uses each matrix as written.
TEST(BasisAgainstCurves, SixDigitMatricesTraceTheOriginalSurface) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> entry(-2, 2);
  std::vector<std::array<double, 16>> written;
  std::vector<std::string> texts;
  const auto add = [&](const double* m) {
    std::array<double, 16> as_written{};
    std::string text = "[";
    for (int i = 0; i < 16; ++i) {
      char digits[32];
      std::snprintf(digits, sizeof digits, "%.6g", m[i]);
      as_written[size_t(i)] = std::strtod(digits, nullptr);
      text += (i ? " " : "") + std::string(digits);
    }
    written.push_back(as_written);
    texts.push_back(text + "]");
  };
  for (const NamedBasis& b : kBases) add(b.matrix);
  for (int r = 0; r < 6; ++r) {
    double m[16];
    for (double& e : m) e = entry(rng);
    add(m);
  }
  ASSERT_NE(written[1][0], kBSpline[0]);  // -0.166667: the general conversion's case
  for (size_t i = 0; i < written.size(); ++i) {
    const size_t j = (i + 3) % written.size();
    SCOPED_TRACE(texts[i] + " x " + texts[j]);
    check_mesh({written[i].data(), texts[i], 1 + int(i % 3), i % 2 == 1},
               {written[j].data(), texts[j], 1 + int((i + 1) % 4), i % 4 >= 2}, rng);
  }
}

// Patch (one piece; steps do not matter) in two different bases.
TEST(BasisAgainstCurves, SinglePatchInTwoBases) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-2, 2), unit(0, 1);
  for (int ub = 0; ub < 5; ++ub)
    for (int vb = 0; vb < 5; ++vb) {
      std::vector<dvec3> pts(16);
      std::ostringstream rib;
      rib.precision(17);
      rib << "WorldBegin\nBasis \"" << kBases[ub].name << "\" 1 \"" << kBases[vb].name
          << "\" 2\nPatch \"bicubic\" \"P\" [";
      for (dvec3& p : pts) {
        p = dvec3(coord(rng), coord(rng), coord(rng));
        rib << p.x << " " << p.y << " " << p.z << " ";
      }
      rib << "]\nWorldEnd\n";
      const Scene s = parse(rib.str());
      ASSERT_EQ(s.primitives.size(), 1u);
      const RefPatch bezier = as_ref(s.primitives[0]);
      for (int k = 0; k < 25; ++k) {
        const double su = unit(rng), tv = unit(rng);
        const dvec3 want =
            direct(pts, 4, 4, kBases[ub].matrix, kBases[vb].matrix, 0, 0, 0, 0, su, tv);
        ASSERT_LT(glm::length(bezier.position(su, tv) - want), 1e-12)
            << kBases[ub].name << " x " << kBases[vb].name;
      }
    }
}

// fixtures/bspline_mesh.rib promises in its header that its uniform b-spline surface spans
// x in [-1.5, 1.5] (it does not interpolate its control points, which span [-2.5, 2.5]); its
// camera transform (Translate along z, Rotate about x) leaves x alone.
TEST(BasisAgainstCurves, BsplineFixtureSpansWhatItsHeaderSays) {
  const Scene s = reyes::parse_rib_file(fixture("bspline_mesh.rib"));
  ASSERT_EQ(s.primitives.size(), 9u);
  for (int r : {0, 3}) {
    EXPECT_NEAR(s.primitives[0].patch.at(r, 0).x, -1.5, 1e-12);
    EXPECT_NEAR(s.primitives[8].patch.at(r, 3).x, 1.5, 1e-12);
  }
}

}  // namespace
