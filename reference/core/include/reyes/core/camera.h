// Camera-space to raster-space projection (RenderMan conventions: left-handed camera space,
// +z into the screen; ScreenWindow maps to the raster with y down).
#pragma once

#include "reyes/core/vec.h"

namespace reyes {

enum class Projection : int { kOrthographic = 0, kPerspective = 1 };

template <typename T>
struct CameraT {
  int xres = 640, yres = 480;
  Projection projection = Projection::kPerspective;
  T inv_tan_half_fov = T(1);  // perspective: screen = xy / (z * tan(fov / 2))
  T screen_left = T(-1), screen_right = T(1), screen_bottom = T(-1), screen_top = T(1);
  T near_clip = T(1e-3), far_clip = T(1e30);

  template <typename U>
  REYES_HD CameraT<U> as() const {
    CameraT<U> c;
    c.xres = xres;
    c.yres = yres;
    c.projection = projection;
    c.inv_tan_half_fov = U(inv_tan_half_fov);
    c.screen_left = U(screen_left);
    c.screen_right = U(screen_right);
    c.screen_bottom = U(screen_bottom);
    c.screen_top = U(screen_top);
    c.near_clip = U(near_clip);
    c.far_clip = U(far_clip);
    return c;
  }
};

using Camera = CameraT<double>;

// Raster x, y in pixels and camera-space depth z. Perspective needs z > 0; callers make sure
// (the Bound stage eye-splits anything that crosses the near plane).
template <typename T>
REYES_HDI Vec3<T> project_to_raster(const CameraT<T>& cam, Vec3<T> p) {
  T sx = p.x, sy = p.y;
  if (cam.projection == Projection::kPerspective) {
    T k = cam.inv_tan_half_fov / p.z;
    sx = p.x * k;
    sy = p.y * k;
  }
  T rx = (sx - cam.screen_left) * (T(cam.xres) / (cam.screen_right - cam.screen_left));
  T ry = (cam.screen_top - sy) * (T(cam.yres) / (cam.screen_top - cam.screen_bottom));
  return Vec3<T>(rx, ry, p.z);
}

}  // namespace reyes
