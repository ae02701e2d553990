// Helpers shared by the oracle's source files (not a public interface).
#pragma once

#include <cstdint>
#include <vector>

#include "reyes/core/fixed_point.h"
#include "reyes/pipeline/stage_data.h"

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

}  // namespace reyes::oracle_detail
