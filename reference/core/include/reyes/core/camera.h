// Camera-space to raster-space projection (RenderMan conventions: left-handed camera space,
// +z into the screen; ScreenWindow maps to the raster with y down).
#pragma once

#include "reyes/core/rounded.h"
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
  // Thin lens (DepthOfField): aperture radius in camera units, and the depth in focus. A radius
  // of 0 is a pinhole (no depth of field), whatever the focal distance.
  T lens_radius = T(0), focal_distance = T(1);

  REYES_HDI bool has_lens() const { return lens_radius > T(0); }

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
    c.lens_radius = U(lens_radius);
    c.focal_distance = U(focal_distance);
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
    sx = mul_rn(p.x, k);
    sy = mul_rn(p.y, k);
  }
  T rx = mul_rn(sx - cam.screen_left, T(cam.xres) / (cam.screen_right - cam.screen_left));
  T ry = mul_rn(cam.screen_top - sy, T(cam.yres) / (cam.screen_top - cam.screen_bottom));
  return Vec3<T>(rx, ry, p.z);
}

// Raster pixels per screen unit in x and y (y is flipped: screen y up, raster y down).
template <typename T>
REYES_HDI T raster_scale_x(const CameraT<T>& cam) {
  return T(cam.xres) / (cam.screen_right - cam.screen_left);
}
template <typename T>
REYES_HDI T raster_scale_y(const CameraT<T>& cam) {
  return T(cam.yres) / (cam.screen_top - cam.screen_bottom);
}

// Thin lens (Cook 1984): seen from lens point L = radius * (lx, ly), (lx, ly) on the unit disk,
// a point at depth z lands where the ray from L through it meets the plane of focus, whose
// pinhole image is the point's own image shifted by L (1 / focal_distance - 1 / z) in screen
// units per inv_tan_half_fov. Points at the focal distance do not move; the shift is the circle
// of confusion's radius times (lx, ly). Returns the raster shift (dx, dy); lens_factor is its
// factor k(z), nondecreasing in z in floating point too (each of its operations is monotone).
template <typename T>
REYES_HDI T lens_factor(const CameraT<T>& cam, T z) {
  return cam.lens_radius * cam.inv_tan_half_fov * (T(1) / cam.focal_distance - T(1) / z);
}
template <typename T>
REYES_HDI void lens_shift_raster(const CameraT<T>& cam, T z, T lx, T ly, T& dx, T& dy) {
  const T k = lens_factor(cam, z);
  dx = mul_rn(k * lx, raster_scale_x(cam));
  dy = mul_rn(-k * ly, raster_scale_y(cam));
}

// The largest raster shift a point at a depth in [zmin, zmax] (both > 0) can get through the
// lens, in x and y: the circle of confusion's radius, 0 without a lens. |1/F - 1/z| is largest
// at an end of the range.
template <typename T>
REYES_HDI void circle_of_confusion_raster(const CameraT<T>& cam, T zmin, T zmax, T& rx, T& ry) {
  rx = ry = T(0);
  if (!cam.has_lens()) return;
  const T inv_f = T(1) / cam.focal_distance;
  T a = inv_f - T(1) / zmin, b = inv_f - T(1) / zmax;
  a = a < T(0) ? -a : a;
  b = b < T(0) ? -b : b;
  const T k = cam.lens_radius * cam.inv_tan_half_fov * (a > b ? a : b);
  rx = mul_rn(k, raster_scale_x(cam));
  ry = mul_rn(k, raster_scale_y(cam));
}

}  // namespace reyes
