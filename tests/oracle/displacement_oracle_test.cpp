// Displacement against answers computed here, not by the renderer: the height-map plane's depth
// at every pixel from the map's formula (tests/support/height_map_fixture.h); the bound that
// lets geometry displaced into view be seen; the warning for a point displaced past its bound;
// and --displacement off, which is exactly the undisplaced scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <sstream>
#include <string>

#include "height_map_fixture.h"
#include "process_helpers.h"
#include "render_cli.h"
#include "reyes/compare/frame_warnings.h"
#include "reyes/compare/oracle.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/scene/rib_parser.h"
#include "rib_test_helpers.h"

namespace reyes {
namespace {

FrameOutput render_file(const std::string& fixture, const std::string& displacement = "on") {
  RenderCliOptions o;
  o.quiet = true;
  o.displacement = displacement;
  const Scene scene = load_scene(std::string(REYES_FIXTURES_DIR) + "/" + fixture + ".rib", o);
  return render_cpu(scene, render_settings_for(o, Backend::kCpu));
}

FrameOutput render_text(const std::string& rib, Scene* scene_out = nullptr) {
  Scene scene = parse_rib_string(rib, "test.rib");
  RenderSettings s;
  FrameOutput f = render_cpu(scene, s);
  if (scene_out) *scene_out = scene;
  return f;
}

// The map as the renderer should look it up: bilinear between texel centres, clamped, from the
// formula's texels (independent of reyes/core/displacement.h).
double map_height(double s, double t) {
  const int n = test::kPlateauMapSize;
  auto texel = [&](int i, int j) {
    i = std::clamp(i, 0, n - 1);
    j = std::clamp(j, 0, n - 1);
    return double(test::plateau_texel(i, j));
  };
  const double x = s * n - 0.5, y = t * n - 0.5;
  const int i = int(std::floor(x)), j = int(std::floor(y));
  const double fx = x - i, fy = y - j;
  return (1 - fy) * ((1 - fx) * texel(i, j) + fx * texel(i + 1, j)) +
         fy * ((1 - fx) * texel(i, j + 1) + fx * texel(i + 1, j + 1));
}

TEST(DisplacementOracle, HeightMapPlaneDepthFollowsTheMapAtEveryPixel) {
  // heightmap_plane.rib: z = 5 - 0.5 h(s, t), s = (x + 1) / 2, t = (1 - y) / 2, raster
  // [64, 192) on both axes; Z is the nearest sample's depth, so it lies between 5 - 0.5 h at
  // the highest and the lowest point of the pixel.
  const FrameOutput f = render_file("heightmap_plane");
  const Image& img = f.image;
  const int z = img.channel_index("Z");
  ASSERT_GE(z, 0);
  double worst = 0;
  int checked = 0;
  for (int py = 64; py < 192; ++py)
    for (int px = 64; px < 192; ++px) {
      double hmin = 1e9, hmax = -1e9;
      for (int a = 0; a <= 8; ++a)
        for (int b = 0; b <= 8; ++b) {
          const double s = (px + a / 8.0 - 64) / 128, t = (py + b / 8.0 - 64) / 128;
          const double h = map_height(s, t);
          hmin = std::min(hmin, h);
          hmax = std::max(hmax, h);
        }
      const double zlo = 5 - 0.5 * hmax, zhi = 5 - 0.5 * hmin, v = img.at(px, py, z);
      const double err = std::max(0.0, std::max(zlo - v, v - zhi));
      worst = std::max(worst, err);
      ++checked;
      EXPECT_LE(err, 2e-3) << "pixel " << px << "," << py << ": Z " << v << " not in [" << zlo
                           << ", " << zhi << "]";
      if (err > 2e-3) return;
    }
  EXPECT_EQ(checked, 128 * 128);
  RecordProperty("worst_depth_error", std::to_string(worst));
}

TEST(DisplacementOracle, HeightMapPlaneNormalsFollowTheRamps) {
  // Shading normals come from the displaced grid. On the middle of each ramp of the plateau
  // (s or t = 1/4 or 3/4, the other on the plateau) the true surface z = 5 - 0.5 h tilts: its
  // normal towards the camera is (dz/dx, dz/dy, -1) with dz/dx = -0.25 h_s, dz/dy = 0.25 h_t,
  // h_s = p'(s) p(t). The undisplaced plane's normal (0, 0, -1) is far from it.
  RenderCliOptions o;
  o.quiet = true;
  const Scene scene = load_scene(std::string(REYES_FIXTURES_DIR) + "/heightmap_plane.rib", o);
  RenderSettings rs = render_settings_for(o, Backend::kCpu);
  rs.keep_stage_data = true;
  const FrameOutput f = render_cpu(scene, rs);
  const StageData& d = f.stages;
  auto dp = [](double x) {  // derivative of plateau_profile
    const double h = 1e-6;
    return (test::plateau_profile(x + h) - test::plateau_profile(x - h)) / (2 * h);
  };
  int checked = 0;
  for (size_t k = 0; k < d.u.size(); ++k) {
    const double s = d.u[k], t = d.v[k];
    const bool on_ramp_s = std::fabs(s - 0.25) < 0.02 || std::fabs(s - 0.75) < 0.02;
    const bool on_ramp_t = std::fabs(t - 0.25) < 0.02 || std::fabs(t - 0.75) < 0.02;
    const bool mid_s = std::fabs(s - 0.5) < 0.08, mid_t = std::fabs(t - 0.5) < 0.08;
    if (!((on_ramp_s && mid_t) || (on_ramp_t && mid_s))) continue;
    const double hs = dp(s) * test::plateau_profile(t), ht = test::plateau_profile(s) * dp(t);
    Vec3<double> expect(-0.25 * hs, 0.25 * ht, -1.0);
    expect = expect * (1.0 / length(expect));
    Vec3<double> n(d.N[3 * k], d.N[3 * k + 1], d.N[3 * k + 2]);
    n = n * (1.0 / length(n));
    ++checked;
    EXPECT_GT(dot(n, expect), std::cos(8 * 3.14159265358979 / 180))
        << "vertex at (s, t) = (" << s << ", " << t << "): N (" << n.x << ", " << n.y << ", " << n.z
        << "), the surface's (" << expect.x << ", " << expect.y << ", " << expect.z << ")";
    if (dot(n, expect) <= std::cos(8 * 3.14159265358979 / 180)) return;
  }
  EXPECT_GT(checked, 100);
}

// A wall x = 2.2, z in [1, 2], seen edge-on from the origin (fov 90: the view ends at x = z), so
// wholly outside the view, whose bump (1.5 high at its centre) reaches back into it (its
// normal, dPdu x dPdv, points to -x).
std::string wall_scene(const std::string& bound) {
  return "Format 64 64 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" [90]\n"
         "WorldBegin\nSurface \"constant\"\n"
         "Displacement \"bumps\" \"amplitude\" [1.5] \"frequency\" [1]\n" +
         bound +
         "Patch \"bilinear\" \"P\" [2.2 -0.5 1  2.2 -0.5 2  2.2 0.5 1  2.2 0.5 2]\nWorldEnd\n";
}

uint64_t covered_pixels(const Image& img) {
  const int a = img.channel_index("A");
  uint64_t n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) n += img.at(x, y, a) > 0 ? 1 : 0;
  return n;
}

TEST(DisplacementOracle, TheBoundLetsGeometryDisplacedIntoViewBeSeen) {
  // The bump's peak, at (u, v) = (1/2, 1/2): (0.7, 0, 1.5), inside the view (x < z).
  const FrameOutput with_bound =
      render_text(wall_scene("Attribute \"displacementbound\" \"sphere\" [1.5]\n"));
  EXPECT_GT(covered_pixels(with_bound.image), 0u);
  EXPECT_EQ(with_bound.stats.displaced_outside_bound, 0u);
  // Without a bound the undisplaced wall is culled before it is displaced: nothing to see, and
  // nothing diced to warn about (what production renderers do too).
  const FrameOutput without = render_text(wall_scene(""));
  EXPECT_EQ(covered_pixels(without.image), 0u);
  EXPECT_EQ(without.stats.culled_frustum, without.stats.patches_in);
}

TEST(DisplacementOracle, APointDisplacedPastItsBoundIsCountedAndWarned) {
  // The wall moved into view, with a bound of a tenth of the displacement: the patch is seen
  // (its hull grown by 0.05 still reaches the view) and every vertex moved farther than 0.05.
  const std::string rib =
      "Format 64 64 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" [90]\n"
      "WorldBegin\nSurface \"constant\"\n"
      "Displacement \"bumps\" \"amplitude\" [0.5] \"frequency\" [1]\n"
      "Attribute \"displacementbound\" \"sphere\" [0.05]\n"
      "Patch \"bilinear\" \"P\" [-0.5 -0.5 2  0.5 -0.5 2  -0.5 0.5 2  0.5 0.5 2]\nWorldEnd\n";
  Scene scene;
  const FrameOutput f = render_text(rib, &scene);
  EXPECT_GT(f.stats.displaced_outside_bound, 0u);
  const std::vector<std::string> lines = render_warning_messages(scene, f.stats);
  bool warned = false;
  for (const std::string& l : lines) warned = warned || l.find("displacementbound") != l.npos;
  EXPECT_TRUE(warned);
  // The same with a sufficient bound: nothing counted.
  std::string ok = rib;
  ok.replace(ok.find("[0.05]"), 6, "[0.5]");
  EXPECT_EQ(render_text(ok).stats.displaced_outside_bound, 0u);
}

TEST(DisplacementOracle, MovingDisplacedGridsPassTheMovingOracle) {
  // mb_translate.rib (the teapot translated over the shutter) with bumps: every motion key is
  // displaced by the same amount along its own normal, and the moving oracle (Embree with
  // ray time on the dump's key positions) agrees with the 3D sampler.
  std::string rib = test::read_text(rib_test::fixture("mb_translate.rib"));
  const std::string motion = "    MotionBegin [0 1]";
  ASSERT_NE(rib.find(motion), std::string::npos);
  rib.insert(rib.find(motion),
             "    Displacement \"bumps\" \"amplitude\" [0.06] \"frequency\" [3]\n"
             "    Attribute \"displacementbound\" \"sphere\" [0.06]\n");
  Scene scene = parse_rib_string(rib, "mb_displaced.rib");
  scene.options.xres = scene.options.yres = 128;
  update_camera(scene.options);
  RenderSettings s;
  s.keep_stage_data = true;
  const FrameOutput f = render_cpu(scene, s);
  ASSERT_GT(f.stages.P_later.size(), 0u);
  EXPECT_EQ(f.stats.displaced_outside_bound, 0u);
  const OracleResult r = run_oracle(f.stages);
  EXPECT_EQ(r.gated_mismatches(), 0u);
  // The later key moved by the translation, not by a different displacement: P_later - P is
  // the same camera-space vector (the Translate's) for every vertex, up to rounding.
  const StageData& d = f.stages;
  const size_t n = d.P.size() / 3;
  const double dx = d.P_later[0] - d.P[0], dy = d.P_later[1] - d.P[1], dz = d.P_later[2] - d.P[2];
  double worst = 0;
  for (size_t v = 0; v < n; ++v)
    worst = std::max({worst, std::fabs(d.P_later[3 * v] - d.P[3 * v] - dx),
                      std::fabs(d.P_later[3 * v + 1] - d.P[3 * v + 1] - dy),
                      std::fabs(d.P_later[3 * v + 2] - d.P[3 * v + 2] - dz)});
  EXPECT_LT(worst, 1e-4);
}

// mb_spin.rib (the teapot turned 0, 12, 24, 36 degrees about its object z axis at four keys)
// with `displacement` inserted before its motion block, rendered with its dumps.
StageData spinning_teapot(const std::string& displacement) {
  std::string rib = test::read_text(rib_test::fixture("mb_spin.rib"));
  const std::string motion = "    MotionBegin [0 0.333333 0.666667 1]";
  EXPECT_NE(rib.find(motion), std::string::npos);
  rib.insert(rib.find(motion), displacement);
  Scene scene = parse_rib_string(rib, "mb_spin_displaced.rib");
  scene.options.xres = scene.options.yres = 96;
  update_camera(scene.options);
  RenderSettings s;
  s.keep_stage_data = true;
  return render_cpu(scene, s).stages;
}

// The camera-space motion from key 0 to key k of mb_spin, from the file's own numbers (its
// Transform, RenderMan's row vectors: p_camera = p_object * Rotate(12 k) * Transform),
// independent of the parser.
glm::dmat4 spin_key_motion(int key) {
  const glm::dmat4 camera =
      glm::make_mat4(rib_test::kTeapotCamera);  // column-major: the row-vector matrix transposed
  const glm::dmat4 turn = glm::rotate(glm::dmat4(1), glm::radians(12.0 * key), glm::dvec3(0, 0, 1));
  return camera * turn * glm::inverse(camera);
}

// Largest distance of a later key's dumped vertex from key 0's vertex moved by that key's
// camera-space motion, over every vertex and key.
double rigid_motion_residual(const StageData& d) {
  const size_t n = d.P.size() / 3;
  const size_t keys = d.P_later.size() / (3 * n) + 1;
  EXPECT_EQ(keys, 4u);
  double worst = 0;
  for (size_t k = 1; k < keys; ++k) {
    const glm::dmat4 motion = spin_key_motion(int(k));
    for (size_t v = 0; v < n; ++v) {
      const glm::dvec3 moved =
          glm::dvec3(motion * glm::dvec4(d.P[3 * v], d.P[3 * v + 1], d.P[3 * v + 2], 1));
      const double* later = &d.P_later[((k - 1) * n + v) * 3];
      worst = std::max(worst, glm::length(moved - glm::dvec3(later[0], later[1], later[2])));
    }
  }
  return worst;
}

TEST(DisplacementOracle, RotatingDisplacedKeysMoveRigidly) {
  // A rotation carries the surface's normal with it, so each key displaced along its own normal
  // is key 0's displaced surface rotated: every later key's vertex is key 0's vertex moved by
  // the key's rotation (a key displaced along another key's normal is off by about the
  // amplitude times the angle, 0.06 x 0.6 here). The undisplaced teapot checks the motion.
  const double undisplaced = rigid_motion_residual(spinning_teapot(""));
  EXPECT_LT(undisplaced, 1e-4);
  const StageData d = spinning_teapot(
      "    Displacement \"bumps\" \"amplitude\" [0.06] \"frequency\" [3]\n"
      "    Attribute \"displacementbound\" \"sphere\" [0.06]\n");
  ASSERT_GT(d.P_later.size(), 0u);
  EXPECT_LT(rigid_motion_residual(d), 1e-4);
}

TEST(DisplacementOracle, DisplacedNormalsAreTheDisplacedSurfacesNormals) {
  // The shading normal of a displaced grid against the finite differences of its displaced
  // positions (its neighbours along u and v), so a reference image regenerated after a change
  // to the displaced normals cannot hide it: the angle stays small on a finely diced grid,
  // where the undisplaced surface's normal is off by the bumps' slope.
  RenderCliOptions o;
  o.quiet = true;
  o.resolution = "128x128";
  o.shading_rate = 0.25f;
  const Scene scene = load_scene(std::string(REYES_FIXTURES_DIR) + "/displaced_sphere.rib", o);
  RenderSettings s = render_settings_for(o, Backend::kCpu);
  s.keep_stage_data = true;
  const StageData d = render_cpu(scene, s).stages;
  ASSERT_FALSE(d.grids.empty());
  size_t compared = 0, off = 0;
  double worst = 0;
  for (const GridHeader& g : d.grids) {
    const auto P = [&](int i, int j) {
      const size_t v = g.vertex_offset + size_t(j) * (g.nu + 1) + size_t(i);
      return glm::dvec3(d.P[3 * v], d.P[3 * v + 1], d.P[3 * v + 2]);
    };
    for (int j = 1; j < g.nv; ++j)
      for (int i = 1; i < g.nu; ++i) {
        const size_t v = g.vertex_offset + size_t(j) * (g.nu + 1) + size_t(i);
        const glm::dvec3 N(d.N[3 * v], d.N[3 * v + 1], d.N[3 * v + 2]);
        const glm::dvec3 du = P(i + 1, j) - P(i - 1, j), dv = P(i, j + 1) - P(i, j - 1);
        const glm::dvec3 fd = glm::cross(du, dv);
        if (glm::length(fd) == 0 || glm::length(N) == 0) continue;
        // Either orientation: the grid's flip decides the sign, the direction is the check.
        const double c = std::fabs(glm::dot(fd, N)) / (glm::length(fd) * glm::length(N));
        const double angle = std::acos(std::min(1.0, c));
        worst = std::max(worst, angle);
        off += angle > 0.05;
        ++compared;
      }
  }
  ASSERT_GT(compared, 10000u);
  // Central differences of a smooth surface on a grid at a quarter-pixel shading rate: within
  // 0.05 rad almost everywhere (a few vertices near the poles' pinched parametrisation aside).
  EXPECT_LT(double(off), 0.001 * double(compared)) << "worst " << worst;
}

TEST(DisplacementOracle, DisplacementOffIsTheUndisplacedScene) {
  // displaced_sphere.rib with --displacement off renders sphere.rib bit for bit.
  const FrameOutput off = render_file("displaced_sphere", "off");
  const FrameOutput plain = render_file("sphere");
  ASSERT_EQ(off.image.data.size(), plain.image.data.size());
  EXPECT_TRUE(off.image.data == plain.image.data);
  EXPECT_EQ(off.stats.micropolygons, plain.stats.micropolygons);
  const FrameOutput on = render_file("displaced_sphere");
  EXPECT_FALSE(on.image.data == plain.image.data);
}

}  // namespace
}  // namespace reyes
