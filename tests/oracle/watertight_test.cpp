// Watertightness: closed and seamed surfaces rendered at several resolutions and shading
// rates, with and without eye splits, and checked by the physical check (Embree on the
// original patches, independent of dicing): zero holes with crack-free dicing. The same
// scenes diced per leaf (each leaf at its own rate) open cracks and the check finds them,
// so the zero is not a check that cannot fail. And the surface reference itself is accurate:
// exact on a plane, converging on a curved surface.
#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "render_cli.h"
#include "reyes/compare/oracle.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {
namespace {

struct Render {
  Scene scene;
  FrameOutput frame;
};

Render render(const std::string& fixture, const std::string& resolution, float shading_rate,
              const std::string& dicing) {
  RenderCliOptions o;
  o.resolution = resolution;
  o.spp = 4;
  o.shading_rate = shading_rate;
  o.dicing = dicing;
  o.quiet = true;
  Render r;
  r.scene = load_scene(std::string(REYES_FIXTURES_DIR) + "/" + fixture + ".rib", o);
  RenderSettings s = render_settings_for(o, Backend::kCpu);
  s.keep_stage_data = true;
  r.frame = render_cpu(r.scene, s);
  return r;
}

std::string holes_text(const PhysicalResult& p) {
  std::string t = std::to_string(p.holes) + " holes";
  for (const PhysicalHole& h : p.hole_samples)
    t += " (" + std::to_string(h.px) + "," + std::to_string(h.py) + " prim " +
         std::to_string(h.prim) + ")";
  return t;
}

using Case = std::tuple<std::string, std::string, float>;
class Watertight : public ::testing::TestWithParam<Case> {};

TEST_P(Watertight, NoHoles) {
  const auto& [fixture, resolution, rate] = GetParam();
  const Render r = render(fixture, resolution, rate, "watertight");
  const PhysicalResult p = run_physical_check(r.scene, r.frame.stages);
  SCOPED_TRACE(holes_text(p));
  EXPECT_GT(p.physical_covered, 0u);
  EXPECT_EQ(p.holes, 0u);
}

// The sphere, the torus and the teapot are closed; shared_edge and bspline_mesh are seamed sheets;
// quadric_sphere, the cube of polygon_mesh and nurbs_torus are closed surfaces of other kinds;
// eye_split crosses the eye plane (eye splits). Resolutions and shading rates move every seam.
INSTANTIATE_TEST_SUITE_P(
    Family, Watertight,
    ::testing::Values(Case{"sphere", "160x160", 1.0f}, Case{"sphere", "300x300", 4.0f},
                      Case{"sphere", "512x512", 0.5f}, Case{"teapot", "256x256", 1.0f},
                      Case{"teapot", "512x512", 1.0f}, Case{"teapot", "384x384", 4.0f},
                      Case{"shared_edge", "200x200", 4.0f}, Case{"shared_edge", "333x250", 1.0f},
                      Case{"bspline_mesh", "256x256", 2.0f}, Case{"eye_split", "256x256", 1.0f},
                      Case{"eye_split", "200x150", 4.0f}, Case{"torus", "256x256", 1.0f},
                      Case{"torus", "400x300", 4.0f}, Case{"torus", "512x512", 0.5f},
                      // Quadric seams and poles, a polygon mesh's shared edges (opposite
                      // directions), a rational NURBS torus's spans and pieces.
                      Case{"quadric_sphere", "160x160", 1.0f},
                      Case{"quadric_sphere", "300x300", 4.0f}, Case{"quadrics", "256x256", 0.5f},
                      Case{"polygon_mesh", "200x200", 1.0f}, Case{"polygon_mesh", "333x250", 4.0f},
                      Case{"nurbs_torus", "256x256", 1.0f}, Case{"primitives", "300x300", 1.0f},
                      Case{"subdiv_cube", "256x256", 1.0f},
                      Case{"subdiv_shapes", "300x300", 1.0f}));

// Displaced surfaces (docs/displacement.md): the true surface is the displaced one, and the
// displaced grids still meet on every shared edge (split seams: both sides displace the
// edge's own vertices along the primitive's normal; patch seams: the bumps vanish there).
INSTANTIATE_TEST_SUITE_P(Displaced, Watertight,
                         ::testing::Values(Case{"displaced_sphere", "256x256", 1.0f},
                                           Case{"displaced_sphere", "300x300", 4.0f},
                                           Case{"displaced_sphere", "512x512", 0.5f},
                                           Case{"displaced_teapot", "512x512", 1.0f},
                                           Case{"displaced_teapot", "384x384", 4.0f},
                                           Case{"heightmap_plane", "256x256", 1.0f},
                                           Case{"displaced_subdiv", "300x300", 1.0f}));

TEST(WatertightFault, PerLeafDicingCracksAndTheCheckFindsIt) {
  // The planted fault: per-side dice rates on shared edges. Every one of these cracks.
  for (const Case& c :
       {Case{"teapot", "512x512", 1.0f}, Case{"sphere", "300x300", 4.0f},
        Case{"eye_split", "256x256", 1.0f}, Case{"displaced_sphere", "256x256", 1.0f},
        Case{"torus", "256x256", 1.0f}}) {
    const auto& [fixture, resolution, rate] = c;
    const Render r = render(fixture, resolution, rate, "per-leaf");
    const PhysicalResult p = run_physical_check(r.scene, r.frame.stages);
    EXPECT_GT(p.holes, 0u) << fixture << " " << resolution;
  }
}

TEST(PhysicalReference, FlatPlaneHasNoDepthErrorAndCurvedConverges) {
  const Render flat = render("flat_patch", "128x128", 1.0f, "watertight");
  const PhysicalResult pf = run_physical_check(flat.scene, flat.frame.stages, {8});
  EXPECT_GT(pf.both, 0u);
  EXPECT_LT(pf.depth_rel_max, 1e-5);  // float rounding only
  const Render sphere = render("sphere", "256x256", 0.25f, "watertight");
  const double coarse = run_physical_check(sphere.scene, sphere.frame.stages, {8}).depth_rel_mean;
  const double mid = run_physical_check(sphere.scene, sphere.frame.stages, {32}).depth_rel_mean;
  const double fine = run_physical_check(sphere.scene, sphere.frame.stages, {128}).depth_rel_mean;
  EXPECT_LT(mid, coarse * 0.5);
  EXPECT_LT(fine, mid);
  EXPECT_LT(fine, 1e-3);
}

}  // namespace
}  // namespace reyes
