// The oracle's tracer for moving or defocused frames: the dump's micropolygons in camera space
// at every motion key, rays at each sample's time from its lens position (see oracle_internal.h).
// Independent of the rasterizer's method: Embree interpolates the vertices between keys and
// intersects the thin-lens ray in camera space; the rasterizer instead projects each sample's
// corners through the lens and covers them with integer edge functions. They agree up to the
// snapping of corners to 1/256 px, which the edge band absorbs.
#include <embree3/rtcore.h>

#include <cmath>
#include <stdexcept>

#include "oracle_internal.h"
#include "reyes/core/camera.h"
#include "reyes/core/grid.h"

namespace reyes::oracle_detail {

struct MovingTracer::Context {
  // Embree geometry user data: the context and which key segment the geometry holds.
  struct Segment {
    const Context* ctx;
    int index;
  };
  std::vector<Segment> segments;
  CameraT<double> cam;
  MotionKeys motion;
  std::vector<std::vector<double>> key_vertices;  // per key, 3 per dump vertex
  const std::vector<TriangleRef>* tris;
  const std::vector<uint32_t>* index;
  const CornerSource* corners;
  std::vector<uint32_t> grid_flags_storage;
  const std::vector<uint32_t>* grid_flags;
  std::vector<uint8_t> sides_one;  // per triangle
  float near_clip, far_clip;

  // Vertex v of key segment `seg` at ray time t, camera space.
  Vec3<double> vertex_at(uint32_t v, int seg, float t) const {
    const std::vector<double>& a = key_vertices[size_t(seg)];
    Vec3<double> p(a[v * 3], a[v * 3 + 1], a[v * 3 + 2]);
    if (motion.count <= 1) return p;
    const std::vector<double>& b = key_vertices[size_t(seg + 1)];
    const float span = motion.time[seg + 1] - motion.time[seg];
    const double w = span > 0 ? double((t - motion.time[seg]) / span) : 0.0;
    return Vec3<double>(p.x + (b[v * 3] - p.x) * w, p.y + (b[v * 3 + 1] - p.y) * w,
                        p.z + (b[v * 3 + 2] - p.z) * w);
  }

  // Triangle prim's vertices in raster space (unsnapped) as the lens point (lx, ly) sees them
  // at time t, and their depths.
  void raster_triangle(uint32_t prim, int seg, float t, double lx, double ly, double x[3],
                       double y[3], double z[3]) const {
    for (int k = 0; k < 3; ++k) {
      const Vec3<double> p = vertex_at((*index)[prim * 3 + size_t(k)], seg, t);
      Vec3<double> r = project_to_raster(cam, p);
      if (cam.has_lens()) {
        double dx, dy;
        lens_shift_raster(cam, p.z, lx, ly, dx, dy);
        r.x += dx;
        r.y += dy;
      }
      x[k] = r.x, y[k] = r.y, z[k] = p.z;
    }
  }
};

namespace {

double signed_area(const double x[3], const double y[3]) {
  return (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
}

// Rejects hits on Sides-1 triangles that face away from the ray's lens point (negative area in
// the rasterizer's winding and y-down raster), and on triangles of zero projected area.
void cull_filter(const RTCFilterFunctionNArguments* args) {
  const auto* data = static_cast<const MovingTracer::Context::Segment*>(args->geometryUserPtr);
  const MovingTracer::Context& c = *data->ctx;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    const double r = c.cam.lens_radius;
    const double lx = r > 0 ? RTCRayN_org_x(args->ray, args->N, i) / r : 0.0;
    const double ly = r > 0 ? RTCRayN_org_y(args->ray, args->N, i) / r : 0.0;
    double x[3], y[3], z[3];
    c.raster_triangle(prim, data->index, RTCRayN_time(args->ray, args->N, i), lx, ly, x, y, z);
    const double area = signed_area(x, y);
    if (area == 0 || (c.sides_one[prim] && area < 0)) args->valid[i] = 0;
  }
}

}  // namespace

MovingTracer::MovingTracer(RTCDevice device, const StageData& d, const CornerSource& cs,
                           const OracleGeometry& g)
    : ctx_(std::make_unique<Context>()) {
  Context& c = *ctx_;
  c.cam = d.info.camera;
  c.motion = d.info.motion;
  c.tris = &g.tris;
  c.index = &g.index;
  c.corners = &cs;
  for (const GridHeader& h : d.grids) c.grid_flags_storage.push_back(h.flags);
  c.grid_flags = &c.grid_flags_storage;
  c.near_clip = cs.target().near_clip;
  c.far_clip = cs.target().far_clip;
  const size_t vertices = d.P.size() / 3;
  c.key_vertices.resize(size_t(c.motion.count));
  for (int k = 0; k < c.motion.count; ++k)
    c.key_vertices[size_t(k)].assign(
        k == 0 ? d.P.begin() : d.P_later.begin() + std::ptrdiff_t(size_t(k - 1) * vertices * 3),
        k == 0 ? d.P.end() : d.P_later.begin() + std::ptrdiff_t(size_t(k) * vertices * 3));
  c.sides_one.resize(g.tris.size());
  for (size_t t = 0; t < g.tris.size(); ++t)
    c.sides_one[t] = (d.grids[g.tris[t].grid].flags & kGridSidesOne) != 0;

  scene_.reset(rtcNewScene(device));
  rtcSetSceneFlags(scene_.get(), RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_HIGH);
  const int segments = c.motion.count > 1 ? c.motion.count - 1 : 1;
  c.segments.resize(size_t(segments));
  for (int s = 0; s < segments && !g.tris.empty(); ++s) {
    c.segments[size_t(s)] = {&c, s};
    const GeometryHandle handle(rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE));
    RTCGeometry geom = handle.get();
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    const int steps = c.motion.count > 1 ? 2 : 1;
    rtcSetGeometryTimeStepCount(geom, unsigned(steps));
    if (steps == 2) rtcSetGeometryTimeRange(geom, c.motion.time[s], c.motion.time[s + 1]);
    for (int step = 0; step < steps; ++step) {
      const std::vector<double>& key = c.key_vertices[size_t(s + step)];
      float* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX,
                                                              unsigned(step), RTC_FORMAT_FLOAT3,
                                                              3 * sizeof(float), vertices));
      for (size_t i = 0; i < vertices * 3; ++i) vb[i] = float(key[i]);
    }
    uint32_t* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), g.tris.size()));
    std::copy(g.index.begin(), g.index.end(), ib);
    rtcSetGeometryUserData(geom, &c.segments[size_t(s)]);
    rtcSetGeometryIntersectFilterFunction(geom, cull_filter);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene_.get(), geom, unsigned(s));
  }
  rtcCommitScene(scene_.get());
}

MovingTracer::~MovingTracer() = default;

void MovingTracer::trace(const SampleView* views, int n, EmbreeHit* out) const {
  const Context& c = *ctx_;
  RTCIntersectContext ictx;
  rtcInitIntersectContext(&ictx);
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  const CameraT<double>& cam = c.cam;
  const double sx_scale = raster_scale_x(cam), sy_scale = raster_scale_y(cam);
  for (int k = 0; k < 16; ++k) {
    valid[k] = k < n ? -1 : 0;
    const SampleView& v = views[k < n ? k : 0];
    // The sample on the screen, then the ray through it from its lens point.
    const double screen_x = cam.screen_left + (double(v.sx) / kSubpixel) / sx_scale;
    const double screen_y = cam.screen_top - (double(v.sy) / kSubpixel) / sy_scale;
    double ox = 0, oy = 0, dx = 0, dy = 0;
    if (cam.projection == Projection::kPerspective) {
      dx = screen_x / cam.inv_tan_half_fov;
      dy = screen_y / cam.inv_tan_half_fov;
      if (cam.has_lens()) {
        // Towards the sample's point on the plane of focus, z advancing by 1 per unit t.
        ox = cam.lens_radius * v.tl.lens_x;
        oy = cam.lens_radius * v.tl.lens_y;
        dx -= ox / cam.focal_distance;
        dy -= oy / cam.focal_distance;
      }
    } else {
      ox = screen_x;
      oy = screen_y;
    }
    set_ray_lane(rh, k, float(ox), float(oy), float(dx), float(dy), c.near_clip, c.far_clip,
                 v.tl.time);
  }
  rtcIntersect16(valid, scene_.get(), &ictx, &rh);
  for (int k = 0; k < n; ++k) {
    out[k] = EmbreeHit{rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID, 0.0f, {~0u, ~0u, 0}};
    if (!out[k].hit) continue;
    const uint32_t prim = rh.hit.primID[k];
    out[k].tri = (*c.tris)[prim];
    // Depth in the rasterizer's definition: camera z interpolated linearly across the
    // triangle's image, its corners as the rasterizer projected and snapped them for this sample
    // (in the dump's precision, as the static oracle's raster-space triangles are).
    const SampleView& v = views[k];
    const TriangleRef& t = out[k].tri;
    RasterPoint rc[4];
    c.corners->corners(t.grid, t.mp, v, rc);
    int idx[3];
    triangle_corners(t.tri, (c.grid_flags->at(t.grid) & kGridFlipNormal) != 0, idx);
    double x[3], y[3], z[3];
    for (int q = 0; q < 3; ++q) {
      x[q] = double(rc[idx[q]].x) / kSubpixel;
      y[q] = double(rc[idx[q]].y) / kSubpixel;
      z[q] = rc[idx[q]].z;
    }
    const double px = double(v.sx) / kSubpixel, py = double(v.sy) / kSubpixel;
    const double area = signed_area(x, y);
    if (area == 0) {
      out[k].depth = float(z[0]);
      continue;
    }
    const double w0 = ((x[1] - px) * (y[2] - py) - (y[1] - py) * (x[2] - px)) / area;
    const double w1 = ((x[2] - px) * (y[0] - py) - (y[2] - py) * (x[0] - px)) / area;
    out[k].depth = float(w0 * z[0] + w1 * z[1] + (1 - w0 - w1) * z[2]);
  }
}

}  // namespace reyes::oracle_detail
