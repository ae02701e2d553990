// Helpers shared by the oracle's source files (not a public interface).
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "embree_handles.h"
#include "reyes/core/fixed_point.h"
#include "reyes/core/rasterize_moving.h"
#include "reyes/core/sampler.h"
#include "reyes/frame/stage_data.h"

namespace reyes::oracle_detail {

// A grid vertex as the rasterizer saw it: fixed-point position, camera depth, guard band.
struct RasterPoint {
  int64_t x, y;
  double z;
  bool valid;
};

std::vector<RasterPoint> dump_raster_points(const StageData& d);
void micropolygon_corners(const StageData& d, uint32_t grid, uint32_t mp, int corner[4]);
// Triangle `tri` of a micropolygon with these corners exactly as the rasterizer sets it up
// (its winding, its Sides-1 cull). Returns 0 when kept, 1 when degenerate, 2 when culled; idx
// gets the corners (0..3) of its vertices.
int corner_triangle(const RasterPoint corner[4], bool sides_one, bool flip, int tri,
                    EdgeTriangle& t, int idx[3]);
double edge_distance(const EdgeTriangle& t, int64_t sx, int64_t sy, int64_t band, bool& in_band);

// A triangle of a dump's micropolygon (tri 0: corners 0-1-2, 1: 0-2-3, in the rasterizer's
// winding).
struct TriangleRef {
  uint32_t grid, mp;
  uint8_t tri;
};

// The micropolygon triangles the oracle traces, with their vertices (indices of dump vertices).
struct OracleGeometry {
  std::vector<uint32_t> grid_leaf_hash;
  std::vector<TriangleRef> tris;
  std::vector<uint32_t> index;  // 3 per triangle
};

// What Embree found for one sample's ray: the triangle and the depth in the rasterizer's
// definition (camera z interpolated across the triangle's image).
struct EmbreeHit {
  bool hit;
  float depth;
  TriangleRef tri;
};

// One sample as the checks see it: pixel, index, fixed-point position, time and lens position.
struct SampleView {
  int px, py, s;
  int64_t sx, sy;
  SampleTimeLens tl;
};

// The rasterizer's corners of any micropolygon for any sample, in the dump's precision: fixed
// for a static frame (snapped once), at the sample's time and through its lens position for a
// moving or defocused one (rasterize_moving.h's moving_corners on the dump's keys). Also the
// frame's time/lens table, for the sample views.
class CornerSource {
 public:
  explicit CornerSource(const StageData& d);
  bool moving() const { return moving_; }
  // False when the rasterizer skipped the micropolygon (guard band, behind the eye).
  bool micropolygon_valid(uint32_t grid, uint32_t mp) const;
  void corners(uint32_t grid, uint32_t mp, const SampleView& v, RasterPoint out[4]) const;
  SampleView view(int px, int py, int s) const;
  const std::vector<RasterPoint>& static_points() const { return points_; }
  const RasterTarget& target() const { return target_; }

 private:
  const StageData& d_;
  bool moving_, is_float_;
  std::vector<RasterPoint> points_;  // static frames
  std::vector<float> time_lens_;
  RasterTarget target_;
};

// Lane k of a ray packet: origin (ox, oy, 0), direction (dx, dy, 1), [tnear, tfar], at `time`,
// with no hit yet (what Embree needs before an intersect).
inline void set_ray_lane(RTCRayHit16& rh, int k, float ox, float oy, float dx, float dy,
                         float tnear, float tfar, float time) {
  rh.ray.org_x[k] = ox;
  rh.ray.org_y[k] = oy;
  rh.ray.org_z[k] = 0.0f;
  rh.ray.dir_x[k] = dx;
  rh.ray.dir_y[k] = dy;
  rh.ray.dir_z[k] = 1.0f;
  rh.ray.tnear[k] = tnear;
  rh.ray.tfar[k] = tfar;
  rh.ray.time[k] = time;
  rh.ray.mask[k] = ~0u;
  rh.ray.flags[k] = 0;
  rh.ray.id[k] = unsigned(k);
  rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
}

// Lane k of a ray packet: the ray through sample `sr` in raster space, along +z from the camera
// plane, [near, far] in depth, at the sample's time (no lens offset).
inline void set_sample_ray(RTCRayHit16& rh, int k, const SampleRecord& sr, float near_clip,
                           float far_clip) {
  set_ray_lane(rh, k, float(sr.x) / float(kSubpixel), float(sr.y) / float(kSubpixel), 0.0f, 0.0f,
               near_clip, far_clip, sr.time);
}

// Moving or defocused frames (oracle_moving.cpp): the micropolygons in camera space, one Embree
// geometry per motion segment (two time steps, present over its part of the shutter), a ray per
// sample from its lens position towards its point on the plane of focus at its time. Sides-1
// triangles that face away from the ray's lens point are rejected the way the rasterizer culls
// them (the sign of the projected area).
class MovingTracer {
 public:
  MovingTracer(RTCDevice device, const StageData& d, const CornerSource& cs,
               const OracleGeometry& g);
  ~MovingTracer();
  MovingTracer(const MovingTracer&) = delete;
  MovingTracer& operator=(const MovingTracer&) = delete;
  void trace(const SampleView* views, int n, EmbreeHit* out) const;

  struct Context;  // what the filter function reads (oracle_moving.cpp)

 private:
  SceneHandle scene_;
  std::unique_ptr<Context> ctx_;
};

}  // namespace reyes::oracle_detail
