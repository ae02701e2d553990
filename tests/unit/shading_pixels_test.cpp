// Shading seen in the final pixels, against closed forms: for each pixel, the mean over its
// samples of the radiance (shading_reference.h) where the sample's eye ray meets the ideal
// surface (a plane, or the unit sphere the Bezier patches approximate) that the orientation and
// Sides make visible: with Sides 1 an outward-facing sphere shows its near side, an
// inward-facing one (Orientation "inside", ReverseOrientation, or "outside" under nothing that
// flips it) its far, inner side. A 1x1 box filter makes each pixel the mean of its own samples.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "reyes/core/records.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/scene/rib_parser.h"
#include "shading_scene.h"

namespace reyes {
namespace {

using namespace test::shading;

// The eye ray through raster point (x, y) of the test scenes' camera (perspective, default
// screen window [-1, 1]^2 for a square frame): direction with z = 1.
dvec3 eye_ray(const ShadingScene& sc, double x, double y) {
  const double t = std::tan(sc.fov * 3.14159265358979323846 / 360);
  const double sx = -1 + 2 * x / sc.width, sy = 1 - 2 * y / sc.height;
  return {sx * t, sy * t, 1};
}

// What a sample's ray sees, or nothing.
struct Hit {
  bool hit = false;
  dvec3 P, N;         // N: the outward normal
  double margin = 0;  // how far inside the surface's silhouette (sphere: discriminant)
};

using Surface = Hit (*)(const ShadingScene&, dvec3 ray);

// The unit sphere at sc.translate: the near intersection when its outward side faces the eye or
// with Sides 2, else (Sides 1, normals inwards) the far one, where the inside faces the eye.
Hit sphere_hit(const ShadingScene& sc, dvec3 d) {
  const dvec3 c = sc.translate;
  const double a = glm::dot(d, d), b = glm::dot(d, c), disc = b * b - a * (glm::dot(c, c) - 1);
  Hit h;
  h.margin = disc / a;
  if (disc <= 0) return h;
  // Do the expected outward normals point away from the centre? (dPdu x dPdv of the camera-space
  // patches does, but for a mirroring transform; outward_sign() says whether to negate it.)
  const RefPatch p = sc.camera_patch(0);
  const bool outward =
      glm::dot(p.normal(0.5, 0.5) * sc.outward_sign(), p.position(0.5, 0.5) - c) > 0;
  const bool far_side = sc.sides == 1 && !outward;
  const double t = (b + (far_side ? 1 : -1) * std::sqrt(disc)) / a;
  h.hit = true;
  h.P = t * d;
  h.N = (h.P - c) * (outward ? 1.0 : -1.0);
  return h;
}

// The plane of the first (bilinear, planar) patch; with Sides 1 only when its outward side faces
// the eye.
Hit plane_hit(const ShadingScene& sc, dvec3 d) {
  const RefPatch p = sc.camera_patch(0);
  const dvec3 n = glm::cross(p.p[3] - p.p[0], p.p[12] - p.p[0]) * sc.outward_sign();
  Hit h;
  const double t = glm::dot(n, p.p[0]) / glm::dot(n, d);
  const bool seen = t > 0 && !(sc.sides == 1 && glm::dot(n, -d) <= 0);
  h.margin = seen ? 1 : -1;
  if (!seen) return h;
  h.hit = true;
  h.P = t * d;
  h.N = n;
  return h;
}

struct PixelCheck {
  int compared = 0, empty = 0, skipped = 0, cracked = 0;
  double worst = 0;
};

// Renders and compares every pixel all of whose samples see the surface well inside its
// silhouette and away from a specular terminator; pixels none of whose samples (nor their
// neighbourhood) see it must be exactly empty. A pixel with a sample that the render leaves
// empty or that sees another depth than the closed form's surface looks through a crack between
// grids diced at different rates along a shared edge (issue 9, crack-free dicing), or at the
// wrong side: counted, not compared, and bounded by the caller.
PixelCheck check_pixels(const ShadingScene& sc, Surface surface, double tolerance) {
  const Scene scene = parse_rib_string(sc.rib(), "shading_pixels.rib");
  RenderSettings settings;
  settings.keep_stage_data = true;
  const FrameOutput out = render_cpu(scene, settings);
  const SamplerParams sp = sampler_for(scene, settings);
  PixelCheck r;
  for (int y = 0; y < sc.height; ++y)
    for (int x = 0; x < sc.width; ++x) {
      dvec3 sum(0);
      int hits = 0;
      bool clear = true, far_from_any = true, seen_through = false;
      for (int s = 0; s < sp.spp(); ++s) {
        const SampleRecord rec = make_sample(sp, x, y, s);
        const Hit h =
            surface(sc, eye_ray(sc, rec.x / double(kSubpixel), rec.y / double(kSubpixel)));
        far_from_any = far_from_any && h.margin < -0.05;
        if (!h.hit) continue;
        ++hits;
        // The sample must see the surface the closed form sees, at its depth (within the Bezier
        // sphere's approximation): else it looks through a crack, or at the wrong side.
        const uint64_t key = out.stages.samples[size_t((y * sc.width + x) * sp.spp() + s)].key;
        seen_through =
            seen_through || key == kEmptyKey || std::fabs(key_depth(key) - h.P.z) > 1e-3 * h.P.z;
        clear = clear && h.margin > 0.05 &&
                !on_specular_terminator(sc.surface, sc.lights, h.P, h.N, 0.03);
        sum += shade(sc.surface, sc.lights, h.P, h.N);
      }
      const Image& im = out.image;
      if (hits == 0 && far_from_any) {
        ++r.empty;
        for (int c = 0; c < 4; ++c) EXPECT_EQ(im.at(x, y, c), 0.0f) << "pixel " << x << "," << y;
        continue;
      }
      if (hits != sp.spp() || !clear) {
        ++r.skipped;
        continue;
      }
      if (seen_through) {  // a crack between grids diced at different rates, or a wrong side
        ++r.cracked;
        continue;
      }
      ++r.compared;
      const dvec3 expected = sum / double(sp.spp());
      for (int c = 0; c < 3; ++c) {
        const double err = std::fabs(im.at(x, y, c) - expected[c]);
        r.worst = std::max(r.worst, err);
        if (err > tolerance)
          ADD_FAILURE() << sc.surface.name() << " pixel " << x << "," << y << " channel " << c
                        << ": rendered " << im.at(x, y, c) << ", closed form " << expected[c];
      }
    }
  return r;
}

// Finer than the grid tests: 72x72 pixels of 3x3 samples, micropolygons of a quarter pixel.
ShadingScene pixel_scene(ShadingScene sc) {
  sc.width = sc.height = 72;
  sc.strata = 3;
  sc.shading_rate = 0.25;
  return sc;
}

const dvec3 kOrange{1, 0.6, 0.2};

std::vector<RefSurface> pixel_surfaces() {
  return {matte(kOrange, 0.7, 0.9), plastic(kOrange, 0.8, 0.6, 0.7, 0.3, {0.9, 1, 0.8}),
          metal({0.8, 0.8, 0.9}, 1, 1, 0.4), surface_of_kind(RefSurface::kShowNormal, kOrange),
          surface_of_kind(RefSurface::kDefault, kOrange)};
}

// Interpolating vertex colours bilinearly over micropolygons of a quarter pixel, and the
// Bezier sphere's 0.03% radial error, move a pixel from the closed form by up to 2.3e-3
// (measured over every case here); a flipped normal or the wrong side of the sphere moves it by
// 0.1 or more.
constexpr double kPixelTolerance = 5e-3;

TEST(ShadingPixels, SphereShowsTheSideItsOrientationAndSidesSelect) {
  for (const RefSurface& surface : pixel_surfaces())
    for (bool mirror : {false, true})
      for (const char* orientation : {"outside", "inside"})
        for (bool reverse : {false, true})
          for (int sides : {1, 2}) {
            ShadingScene sc = pixel_scene(lit_sphere(surface));
            sc.mirror_x = mirror;
            sc.orientation = orientation;
            sc.reverse = reverse;
            sc.sides = sides;
            SCOPED_TRACE(sc.describe());
            const PixelCheck r = check_pixels(sc, sphere_hit, kPixelTolerance);
            EXPECT_GT(r.compared, 400);
            EXPECT_LE(r.cracked, r.compared / 50) << "more cracks than issue 9 accounts for";
            EXPECT_GT(r.empty, 1000);
          }
}

TEST(ShadingPixels, PlaneMatchesTheClosedForm) {
  for (const RefSurface& surface : pixel_surfaces())
    for (const char* orientation : {"outside", "inside"})
      for (int sides : {1, 2}) {
        ShadingScene sc = pixel_scene(lit_plane(surface));
        sc.orientation = orientation;
        sc.sides = sides;
        SCOPED_TRACE(sc.describe());
        const PixelCheck r = check_pixels(sc, plane_hit, kPixelTolerance);
        const bool culled = sides == 1 && sc.outward_sign() > 0;  // faces away: nothing drawn
        if (culled) {
          EXPECT_EQ(r.compared, 0);
          EXPECT_EQ(r.empty, sc.width * sc.height);
        } else {
          EXPECT_GT(r.compared, sc.width * sc.height * 9 / 10);
          EXPECT_LE(r.cracked, r.compared / 50) << "more cracks than issue 9 accounts for";
        }
      }
}

}  // namespace
}  // namespace reyes
