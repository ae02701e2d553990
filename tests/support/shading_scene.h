// Scenes for the shading tests: patches, lights, one surface and the orientation attributes,
// written as RIB for the renderer and evaluated by shading_reference.h for the expectation.
// The camera is RenderMan's default (eye at the origin looking down +z), perspective.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "shading_reference.h"

namespace reyes::test::shading {

struct ShadingScene {
  int width = 64, height = 64;
  int strata = 2;
  double fov = 40;
  double shading_rate = 1;
  std::vector<RefLight> lights;
  RefSurface surface;
  std::vector<RefPatch> patches;  // object space
  dvec3 translate{0, 0, 0};       // object to camera: mirror x (Scale -1 1 1), then translate
  bool mirror_x = false;
  int sides = 2;
  std::string orientation = "outside";  // "outside", "inside", "lh" or "rh"
  bool reverse = false;                 // ReverseOrientation after Orientation

  std::string rib() const {
    std::ostringstream s;
    s.precision(17);
    s << "Format " << width << " " << height << " 1\nPixelSamples " << strata << " " << strata
      << "\nPixelFilter \"box\" 1 1\nShadingRate " << shading_rate
      << "\nProjection \"perspective\" \"fov\" [" << fov << "]\nWorldBegin\n";
    for (const RefLight& l : lights) s << l.rib();
    s << "AttributeBegin\nSides " << sides << "\nOrientation \"" << orientation << "\"\n"
      << (reverse ? "ReverseOrientation\n" : "") << surface.rib() << "Translate " << translate.x
      << " " << translate.y << " " << translate.z << "\n"
      << (mirror_x ? "Scale -1 1 1\n" : "");
    for (const RefPatch& p : patches) s << p.rib();
    s << "AttributeEnd\nWorldEnd\n";
    return s.str();
  }

  // Patch i in camera space.
  RefPatch camera_patch(size_t i) const {
    RefPatch p = patches[i];
    for (dvec3& q : p.p) q = dvec3(mirror_x ? -q.x : q.x, q.y, q.z) + translate;
    return p;
  }

  std::string describe() const {
    return std::string(surface.name()) + " Orientation " + orientation +
           (reverse ? " + ReverseOrientation" : "") + ", Sides " + std::to_string(sides) +
           (mirror_x ? ", mirrored" : "");
  }

  // +1 when the outward normal is dPdu x dPdv of the camera-space patch, -1 when it is the
  // opposite. "outside" keeps the normal the patch was modelled with (object-space dPdu x dPdv,
  // which a mirroring transform turns around in camera space); "inside" reverses it; "lh" is
  // dPdu x dPdv in (left-handed) camera space, "rh" its opposite; ReverseOrientation swaps
  // outside/inside and lh/rh.
  double outward_sign() const {
    std::string o = orientation;
    if (reverse)
      o = o == "outside" ? "inside" : o == "inside" ? "outside" : o == "lh" ? "rh" : "lh";
    if (o == "lh") return 1;
    if (o == "rh") return -1;
    const double modelled = mirror_x ? -1 : 1;
    return o == "outside" ? modelled : -modelled;
  }
};

// The lights every shading test uses: ambient, a coloured distant light from the upper left
// front, and a nearby coloured point light, so that falloff, N.L, N.H and both branches of
// faceforward vary over the surfaces.
inline std::vector<RefLight> test_lights(dvec3 point_light) {
  return {ambient(0.15), distant(0.8, {1, 2, -1}, {0, 0, 0}, {1, 0.9, 0.8}),
          point(3, point_light, {0.9, 1, 1.1})};
}

// A unit sphere of Bezier patches centred at (0.2, -0.1, 5), under test_lights with the point
// light outside it.
inline ShadingScene lit_sphere(const RefSurface& surface) {
  ShadingScene sc;
  sc.surface = surface;
  sc.lights = test_lights({2, 1.5, 3});
  sc.patches = unit_sphere_patches();
  sc.translate = {0.2, -0.1, 5};
  return sc;
}

// A plane tilted away from the eye (z = 4 + 2y/3) that fills the frame, under test_lights with
// the point light between it and the eye; its dPdu x dPdv points away from the eye.
inline ShadingScene lit_plane(const RefSurface& surface) {
  ShadingScene sc;
  sc.surface = surface;
  sc.lights = test_lights({0.5, 0.8, 2.5});
  sc.patches = {bilinear_patch({-6, -4.5, 1}, {6, -4.5, 1}, {-6, 6, 8}, {6, 6, 8})};
  return sc;
}

}  // namespace reyes::test::shading
