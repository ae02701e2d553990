// Per-sample bounds of the forward error model: a covered sample's depth and colour from its
// winner's corners (at the sample's time and lens position on moving or defocused frames), and
// whether the snap of a corner, and so the sample's coverage, can change. See error_bounds.h.
#include <algorithm>
#include <cmath>

#include "reyes/compare/error_bounds.h"
#include "reyes/core/float_error.h"
#include "reyes/core/grid.h"
#include "reyes/core/rasterize_moving.h"
#include "reyes/core/sampler.h"

namespace reyes {

namespace fe = float_error;

namespace {

// One corner of a sample's winner as that sample saw it.
struct SampleCorner {
  double x, y;     // raster position, unsnapped, in the dump's arithmetic
  int64_t fx, fy;  // snapped
  double z, ez;    // camera depth and its bound
  double er;       // raster position bound (pixels)
  double margin;   // snap margin in units against both implementations' errors
  size_t vertex;
};

// Gradient (per fixed-point unit) of an affine function over the triangle of corners a, b, c
// with values fa, fb, fc; 0 for a degenerate triangle (it covers nothing).
double affine_gradient(const SampleCorner& a, const SampleCorner& b, const SampleCorner& c,
                       double fa, double fb, double fc) {
  const double x1 = double(b.fx - a.fx), y1 = double(b.fy - a.fy);
  const double x2 = double(c.fx - a.fx), y2 = double(c.fy - a.fy);
  const double area = x1 * y2 - y1 * x2;
  if (area == 0) return 0;
  const double gx = ((fb - fa) * y2 - (fc - fa) * y1) / area;
  const double gy = ((fc - fa) * x1 - (fb - fa) * x2) / area;
  return std::hypot(gx, gy);
}

// The larger gradient over the micropolygon's two triangles (0-1-2 and 0-2-3).
double quad_gradient(const SampleCorner c[4], const double f[4]) {
  return std::max(affine_gradient(c[0], c[1], c[2], f[0], f[1], f[2]),
                  affine_gradient(c[0], c[2], c[3], f[0], f[2], f[3]));
}

template <typename T>
int64_t snap_unit(double v) {
  return int64_t(snapped_units(T(v)));
}

}  // namespace

struct SampleBounder::Impl {
  const StageData& d;
  const DumpBounds& b;
  double ratio;  // 1 + other_u / u: the margin is taken against both implementations' errors
  bool moving, is_float;
  size_t vertices;

  Impl(const StageData& d_, const DumpBounds& b_, double other_u)
      : d(d_),
        b(b_),
        ratio(1 + other_u / b_.u),
        moving(d_.info.motion.count > 1 || d_.info.camera.has_lens()),
        is_float(d_.info.precision != "double"),
        vertices(d_.P.size() / 3) {}

  Vec3d key_position(size_t v, int key) const {
    const double* p = key == 0 ? &d.P[v * 3] : &d.P_later[(size_t(key - 1) * vertices + v) * 3];
    return Vec3d(p[0], p[1], p[2]);
  }
  double key_error(size_t v, int key, int c) const {
    return key == 0 ? double(b.vertex[v].P[c]) : double(b.later(size_t(key), v, c));
  }

  template <typename T>
  void place(SampleCorner& c, const SampleTimeLens& tl) const {
    const CameraT<double>& cam = d.info.camera;
    const size_t v = c.vertex;
    if (!moving) {
      c.x = b.raster_x[v];
      c.y = b.raster_y[v];
      c.z = d.P[v * 3 + 2];
      c.ez = b.vertex[v].P[2];
      c.er = b.vertex[v].raster;
    } else {
      int seg = 0;
      float w = 0;
      motion_segment(d.info.motion, tl.time, seg, w);
      const int slots = d.info.motion_slots();
      const int k0 = std::min(seg, slots - 1), k1 = std::min(seg + 1, slots - 1);
      const Vec3d a = key_position(v, k0), bb = key_position(v, k1);
      // The renderer's own arithmetic (moving_corners), unsnapped.
      Vec3<T> keys[2] = {Vec3<T>(a), Vec3<T>(bb)};
      const Vec3<T> p = slots == 1 ? keys[0] : interpolate_keys<2>(keys, 0, w);
      const Vec3<T> r = lens_raster_position(cam.as<T>(), p, tl);
      c.x = double(r.x);
      c.y = double(r.y);
      c.z = double(p.z);
      double e[3];
      for (int q = 0; q < 3; ++q)
        e[q] = slots == 1 || w == 0.0f
                   ? key_error(v, k0, q)
                   : fe::key_interpolation_error(key_error(v, k0, q), key_error(v, k1, q), a[q],
                                                 bb[q], b.u);
      c.ez = e[2];
      const Vec3d pd(double(p.x), double(p.y), double(p.z));
      double ex, ey;
      fe::raster_position_error(cam, pd.x, pd.y, pd.z, e, b.u, ex, ey);
      if (cam.has_lens()) {
        ex += fe::lens_shift_error(pd.z, e[2], cam.lens_radius, cam.inv_tan_half_fov,
                                   cam.focal_distance, tl.lens_x, raster_scale_x(cam), b.u) +
              fe::gamma(1, b.u) * std::fabs(c.x);
        ey += fe::lens_shift_error(pd.z, e[2], cam.lens_radius, cam.inv_tan_half_fov,
                                   cam.focal_distance, tl.lens_y, raster_scale_y(cam), b.u) +
              fe::gamma(1, b.u) * std::fabs(c.y);
      }
      c.er = std::max(ex, ey);
    }
    c.fx = snap_unit<T>(c.x);
    c.fy = snap_unit<T>(c.y);
    c.margin =
        std::min(fe::snap_margin(c.x, c.er * ratio, b.u), fe::snap_margin(c.y, c.er * ratio, b.u));
  }

  SampleBound bound(size_t i) const {
    SampleBound out;
    const SampleDumpRecord& rec = d.samples[i];
    if (rec.key == kEmptyKey || rec.grid >= d.grids.size()) return out;
    const int spp = d.info.sampler.spp();
    const size_t pixel = i / size_t(spp);
    const int s = int(i % size_t(spp));
    const int px = int(pixel % size_t(d.info.width)), py = int(pixel / size_t(d.info.width));
    const GridHeader& h = d.grids[rec.grid];
    uint32_t idx[4];
    micropolygon_corner_indices(h.nu, rec.mp, idx);
    SampleTimeLens tl{0, 0, 0};
    if (moving)
      tl = time_lens_entry(d.info.sampler, d.info.width,
                           time_lens_index(d.info.sampler, d.info.width, px, py, s));
    SampleCorner c[4];
    double zmin = INFINITY, zmax = -INFINITY, ez = 0;
    for (int q = 0; q < 4; ++q) {
      c[q].vertex = h.vertex_offset + idx[q];
      if (is_float)
        place<float>(c[q], tl);
      else
        place<double>(c[q], tl);
      zmin = std::min(zmin, c[q].z);
      zmax = std::max(zmax, c[q].z);
      ez = std::max(ez, c[q].ez);
      out.snap_unstable = out.snap_unstable || c[q].margin <= 0;
      out.color_ill = out.color_ill || b.vertex[c[q].vertex].ill != kWellConditioned;
    }
    const double zmag = std::max(std::fabs(zmin), std::fabs(zmax));
    out.depth = fe::interpolation_error(ez, zmag, b.u);
    const double z4[4] = {c[0].z, c[1].z, c[2].z, c[3].z};
    if (out.snap_unstable) out.depth += fe::snap_shift_error(quad_gradient(c, z4), zmax - zmin);
    for (int ch = 0; ch < 3; ++ch) {
      double f[4], e = 0, lo = INFINITY, hi = -INFINITY;
      for (int q = 0; q < 4; ++q) {
        f[q] = d.Ci[c[q].vertex * 3 + size_t(ch)];
        e = std::max(e, double(b.vertex[c[q].vertex].Ci[ch]));
        lo = std::min(lo, f[q]);
        hi = std::max(hi, f[q]);
      }
      out.color[ch] =
          e + fe::gamma(fe::kColorResolveRoundings, b.u) * std::max(std::fabs(lo), std::fabs(hi));
      if (out.snap_unstable) out.color[ch] += fe::snap_shift_error(quad_gradient(c, f), hi - lo);
    }
    if (out.snap_unstable) {
      int32_t sx, sy;
      sample_position(d.info.sampler, px, py, s, sx, sy);
      static const int edges[5][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}};
      for (const auto& e : edges) {
        const SampleCorner &p = c[e[0]], &q = c[e[1]];
        if (p.margin > 0 && q.margin > 0) continue;
        const double ex = double(q.fx - p.fx), ey = double(q.fy - p.fy);
        const double ef = ex * (double(sy) - double(p.fy)) - ey * (double(sx) - double(p.fx));
        if (std::fabs(ef) <= fe::kCoverageReachUnits * std::hypot(ex, ey) + 1)
          out.coverage_unstable = true;
      }
    }
    return out;
  }
};

SampleBounder::SampleBounder(const StageData& d, const DumpBounds& b, double other_u)
    : impl_(new Impl(d, b, other_u)) {}
SampleBounder::~SampleBounder() = default;
SampleBound SampleBounder::bound(size_t i) const {
  return impl_->bound(i);
}

}  // namespace reyes
