// Scenes built in code for pipeline tests (no parser involved), with known answers.
#pragma once

#include <cmath>
#include <random>

#include "reyes/scene/scene.h"

namespace reyes::test {

// A bilinear-as-bicubic flat patch from (x0,y0) to (x1,y1) at depth z, row-major along u.
inline BezierPatch<double> flat_patch(double x0, double y0, double x1, double y1, double z) {
  BezierPatch<double> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      p.at(r, c) = Vec3d(x0 + (x1 - x0) * c / 3.0, y0 + (y1 - y0) * r / 3.0, z);
  return p;
}

// Orthographic camera whose screen window equals the raster: screen x = raster x, and screen
// y = H - raster y (RenderMan's y is up). A point (x, H - y) in camera space lands on raster
// (x, y).
inline Scene orthographic_raster_scene(int w, int h, int strata) {
  Scene s;
  s.options.xres = w;
  s.options.yres = h;
  s.options.projection = Projection::kOrthographic;
  s.options.screen_window_set = true;
  s.options.screen_window[0] = 0;
  s.options.screen_window[1] = w;
  s.options.screen_window[2] = 0;
  s.options.screen_window[3] = h;
  s.options.pixel_samples_x = s.options.pixel_samples_y = strata;
  s.options.filter = {FilterType::kBox, 1, 1};
  update_camera(s.options);
  Material constant;
  constant.surface = SurfaceType::kConstant;
  s.materials = {Material{}, constant};
  return s;
}

// A wavy, curved surface in front of a perspective camera: splits, several grids, shading.
inline Scene wavy_scene(int w, int h, int strata, unsigned seed = 7) {
  Scene s;
  s.options.xres = w;
  s.options.yres = h;
  s.options.projection = Projection::kPerspective;
  s.options.fov = 40;
  s.options.pixel_samples_x = s.options.pixel_samples_y = strata;
  update_camera(s.options);
  Material plastic;
  plastic.surface = SurfaceType::kPlastic;
  plastic.Cs[0] = 0.9f, plastic.Cs[1] = 0.6f, plastic.Cs[2] = 0.3f;
  s.materials = {Material{}, plastic};
  Light amb;
  amb.type = LightType::kAmbient;
  amb.color[0] = amb.color[1] = amb.color[2] = 0.1f;
  Light dist;
  dist.type = LightType::kDistant;
  dist.direction[0] = 0.3f, dist.direction[1] = -0.5f, dist.direction[2] = 1.0f;
  s.lights = {amb, dist};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> bump(-0.4, 0.4);
  for (int py = 0; py < 2; ++py)
    for (int px = 0; px < 2; ++px) {
      Primitive prim;
      prim.material = 1;
      prim.sides = (px + py) % 2 ? 1 : 2;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
          prim.patch.at(r, c) =
              Vec3d(-1.5 + 1.5 * px + 0.5 * c, -1.5 + 1.5 * py + 0.5 * r, 5.0 + bump(rng));
      s.primitives.push_back(prim);
    }
  return s;
}

}  // namespace reyes::test
