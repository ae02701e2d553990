// Helpers shared by the oracle's source files (not a public interface).
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

#include "reyes/core/fixed_point.h"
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
int micropolygon_triangle(const StageData& d, const std::vector<RasterPoint>& rp, uint32_t grid,
                          uint32_t mp, int tri, EdgeTriangle& t, int vertex[3]);
bool micropolygon_valid(const StageData& d, const std::vector<RasterPoint>& rp, uint32_t grid,
                        uint32_t mp);
double edge_distance(const EdgeTriangle& t, int64_t sx, int64_t sy, int64_t band, bool& in_band);

// Lane k of a ray packet: the ray through sample `sr` in raster space, along +z from the camera
// plane, [near, far] in depth, at the sample's time (no lens offset: no depth of field yet).
inline void set_sample_ray(RTCRayHit16& rh, int k, const SampleRecord& sr, float near_clip,
                           float far_clip) {
  rh.ray.org_x[k] = float(sr.x) / float(kSubpixel);
  rh.ray.org_y[k] = float(sr.y) / float(kSubpixel);
  rh.ray.org_z[k] = 0.0f;
  rh.ray.dir_x[k] = 0.0f;
  rh.ray.dir_y[k] = 0.0f;
  rh.ray.dir_z[k] = 1.0f;
  rh.ray.tnear[k] = near_clip;
  rh.ray.tfar[k] = far_clip;
  rh.ray.time[k] = sr.time;
  rh.ray.mask[k] = ~0u;
  rh.ray.flags[k] = 0;
  rh.ray.id[k] = unsigned(k);
}

}  // namespace reyes::oracle_detail
