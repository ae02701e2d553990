// Shade against closed-form answers, grid vertex by grid vertex: a tilted plane and a sphere of
// Bezier patches under ambient, distant and point lights, each built-in surface, both
// orientations (Orientation, ReverseOrientation, a mirroring transform) and Sides 1 and 2. At
// every vertex of every shaded grid (StageData, as a dump holds it) the renderer's P must lie on
// the patch at the vertex's (u, v), and its Ci must equal the radiance that
// shading_reference.h computes there from the exact surface normal; with Sides 1 the grids that
// face away (by the expected outward normal) must be culled and those facing the eye kept.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "reyes/cpu/cpu_renderer.h"
#include "reyes/scene/rib_parser.h"
#include "shading_scene.h"

namespace reyes {
namespace {

using namespace test::shading;

struct GridCheck {
  size_t vertices = 0, skipped_degenerate = 0, skipped_terminator = 0;
  double worst_p = 0, worst_ci = 0;
  int grids_facing_away = 0, culled_but_facing = 0;
};

// Tolerances on Ci (absolute, on values of order 1). A double render's Ci differ from the
// closed form only by their rounding to float (measured worst 1.4e-7); a float render carries
// ~1e-7 relative error in P and N, which pow(N.H, 1/roughness) multiplies by up to 1/roughness
// (measured worst 2.4e-5 over every case here). Changing any formula's constant by 0.1% moves
// Ci by ~1e-3, far above both.
double ci_tolerance(Precision p) {
  return p == Precision::kDouble ? 1e-6 : 1e-4;
}

GridCheck check_grids(const ShadingScene& sc, Precision precision) {
  const Scene scene = parse_rib_string(sc.rib(), "shading.rib");
  RenderSettings settings;
  settings.precision = precision;
  settings.keep_stage_data = true;
  const FrameOutput out = render_cpu(scene, settings);
  const StageData& d = out.stages;
  const double sign = sc.outward_sign();
  const double p_tol = precision == Precision::kDouble ? 1e-12 : 4e-6;
  GridCheck r;
  for (const GridHeader& g : d.grids) {
    const RefPatch patch = sc.camera_patch(g.prim_id);
    const LeafRecord& leaf = d.leaves[g.leaf_index];
    const size_t n = size_t(g.nu + 1) * size_t(g.nv + 1);
    bool any_facing = false;
    for (size_t k = 0; k < n; ++k) {
      const size_t v = g.vertex_offset + k;
      // Vertex (i, j) of an nu x nv grid over the leaf's (dyadic, exact) parameter range.
      // Crack-free dicing moves boundary vertices along their edge (to the edge's own
      // vertices): those keep their row or column and stay inside the leaf, and are checked
      // at their own parameters.
      const int i = int(k % size_t(g.nu + 1)), j = int(k / size_t(g.nu + 1));
      double pu = leaf.u0 + (leaf.u1 - leaf.u0) * double(i) / g.nu;
      double pv = leaf.v0 + (leaf.v1 - leaf.v0) * double(j) / g.nv;
      const bool boundary = i == 0 || j == 0 || i == g.nu || j == g.nv;
      if (boundary) {
        EXPECT_TRUE(d.u[v] >= leaf.u0 && d.u[v] <= leaf.u1 && d.v[v] >= leaf.v0 &&
                    d.v[v] <= leaf.v1);
        if (i == 0 || i == g.nu) {
          EXPECT_EQ(d.u[v], i == 0 ? leaf.u0 : leaf.u1);
        }
        if (j == 0 || j == g.nv) {
          EXPECT_EQ(d.v[v], j == 0 ? leaf.v0 : leaf.v1);
        }
        pu = d.u[v];
        pv = d.v[v];
      }
      EXPECT_NEAR(d.u[v], pu, 1e-6) << "u of grid vertex " << i << "," << j;
      EXPECT_NEAR(d.v[v], pv, 1e-6) << "v of grid vertex " << i << "," << j;
      const dvec3 P_dump(d.P[v * 3], d.P[v * 3 + 1], d.P[v * 3 + 2]);
      const dvec3 P = patch.position(pu, pv);
      const double dp = glm::length(P_dump - P);
      r.worst_p = std::max(r.worst_p, dp);
      EXPECT_LE(dp, p_tol * std::max(1.0, glm::length(P)))
          << "grid vertex off the patch at u " << pu << " v " << pv;
      const dvec3 N = patch.normal(pu, pv) * sign;
      if (glm::length(N) < 1e-6) {  // a collapsed edge (the sphere's poles): no normal here
        ++r.skipped_degenerate;
        continue;
      }
      any_facing = any_facing || glm::dot(N, -P) > 0;
      if (on_specular_terminator(sc.surface, sc.lights, P, N)) {
        ++r.skipped_terminator;
        continue;
      }
      const dvec3 expected = shade(sc.surface, sc.lights, P, N);
      ++r.vertices;
      for (int c = 0; c < 3; ++c) {
        const double got = d.Ci[v * 3 + size_t(c)];
        const double err = std::fabs(got - expected[c]);
        r.worst_ci = std::max(r.worst_ci, err);
        if (!(err <= ci_tolerance(precision) * std::max(1.0, std::fabs(expected[c]))))
          ADD_FAILURE() << sc.surface.name() << " Ci[" << c << "] at P (" << P.x << " " << P.y
                        << " " << P.z << "): renderer " << got << ", closed form " << expected[c];
      }
    }
    if (!any_facing) ++r.grids_facing_away;
  }
  // Sides 1: a leaf culled as back-facing must face away at its centre (by the expected
  // outward normal), and no kept grid may face away at every vertex.
  if (sc.sides == 1) {
    for (const LeafRecord& l : d.leaves) {
      if (l.outcome != uint8_t(LeafOutcome::kCulledBackface)) continue;
      const RefPatch patch = sc.camera_patch(l.prim_id);
      const double u = 0.5 * (l.u0 + l.u1), v = 0.5 * (l.v0 + l.v1);
      const dvec3 N = patch.normal(u, v) * sign;
      if (glm::dot(N, -patch.position(u, v)) >
          0.05 * glm::length(N) * glm::length(patch.position(u, v)))
        ++r.culled_but_facing;
    }
    EXPECT_EQ(r.culled_but_facing, 0) << "leaves culled as back-facing that face the eye";
    EXPECT_EQ(r.grids_facing_away, 0) << "Sides 1 grids kept that face away everywhere";
  }
  return r;
}

const dvec3 kOrange{1, 0.6, 0.2};

std::vector<RefSurface> every_surface() {
  return {constant_surface(kOrange),
          matte(kOrange, 0.7, 0.9),
          matte(kOrange, 1, 1, false),
          plastic(kOrange, 0.8, 0.6, 0.7, 0.15, {0.9, 1, 0.8}),
          default_plastic(kOrange),
          metal(kOrange, 0.6, 0.9, 0.2),
          metal({0.8, 0.8, 0.9}, 1, 1, 0.1),
          surface_of_kind(RefSurface::kShowNormal, kOrange),
          surface_of_kind(RefSurface::kDefault, kOrange)};
}

struct Attributes {
  std::string orientation;
  bool reverse;
  bool faces_eye;  // the plane's expected outward normal faces the eye
};
const Attributes kPlaneAttributes[] = {{"outside", false, false}, {"inside", false, true},
                                       {"outside", true, true},   {"inside", true, false},
                                       {"lh", false, false},      {"rh", false, true}};

class ShadingGrid : public ::testing::TestWithParam<RefSurface> {};
}  // namespace
}  // namespace reyes

namespace reyes::test::shading {
void PrintTo(const RefSurface& s, std::ostream* os) {
  *os << s.name() << " " << s.params;
}
}  // namespace reyes::test::shading

namespace reyes {
namespace {

TEST_P(ShadingGrid, PlaneMatchesTheClosedForm) {
  for (Precision precision : {Precision::kFloat, Precision::kDouble})
    for (const Attributes& at : kPlaneAttributes)
      for (int sides : {1, 2}) {
        ShadingScene sc = lit_plane(GetParam());
        sc.orientation = at.orientation;
        sc.reverse = at.reverse;
        sc.sides = sides;
        SCOPED_TRACE(std::string(sc.surface.name()) + " Orientation " + at.orientation +
                     (at.reverse ? " + ReverseOrientation" : "") + ", Sides " +
                     std::to_string(sides) + ", " + precision_name(precision));
        ASSERT_EQ(sc.outward_sign() > 0, !at.faces_eye);  // the scene is what the table says
        const GridCheck r = check_grids(sc, precision);
        if (sides == 1 && !at.faces_eye) {
          EXPECT_EQ(r.vertices, 0u) << "a plane facing away survived Sides 1";
        } else {
          EXPECT_GT(r.vertices, 500u);
        }
      }
}

// The sphere: normals in every direction, so both branches of faceforward and lights behind the
// surface (N.L <= 0) are exercised; poles are collapsed edges.
TEST_P(ShadingGrid, SphereMatchesTheClosedForm) {
  for (bool mirror : {false, true})
    for (const char* orientation : {"outside", "inside"})
      for (int sides : {1, 2}) {
        ShadingScene sc = lit_sphere(GetParam());
        sc.mirror_x = mirror;
        sc.orientation = orientation;
        sc.sides = sides;
        SCOPED_TRACE(sc.describe());
        const GridCheck r = check_grids(sc, Precision::kFloat);
        EXPECT_GT(r.vertices, 200u);
      }
}

INSTANTIATE_TEST_SUITE_P(Surfaces, ShadingGrid, ::testing::ValuesIn(every_surface()),
                         [](const ::testing::TestParamInfo<RefSurface>& info) {
                           return std::string(info.param.name()) + "_" + std::to_string(info.index);
                         });

// Each light type alone: a light's own contribution is checked without the others' hiding it.
TEST(ShadingGridLights, EachLightAloneMatchesTheClosedForm) {
  const std::vector<std::vector<RefLight>> alone = {
      {ambient(0.7)},
      {distant(1.2, {-1, 0.5, -2}, {0.5, 0, 1})},
      {distant(0.9, {0, 0, 0}, {0, 0, 1})},  // the defaults: light travelling along +z
      {point(2.5, {-0.8, 0.3, 2})},
      {point(6, {1.5, -1, 0.5}, {0.3, 0.6, 1})}};
  for (const auto& lights : alone) {
    ShadingScene sc = lit_plane(plastic(kOrange, 0.8, 0.6, 0.7, 0.15, {0.9, 1, 0.8}));
    sc.lights = lights;
    sc.orientation = "inside";
    SCOPED_TRACE(lights[0].rib());
    const GridCheck r = check_grids(sc, Precision::kDouble);
    EXPECT_GT(r.vertices, 500u);
  }
}

}  // namespace
}  // namespace reyes
