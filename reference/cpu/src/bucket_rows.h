// Sample + Filter bucket row by bucket row (bucket_rows.cpp): peak sample memory is a few rows
// of width x row height x spp, not the whole frame's.
#pragma once

#include "filter.h"
#include "stages.h"

namespace reyes::detail {

// The frame's image, byte-identical to sampling the whole frame and filtering it
// (filter_samples); sets samples_tested, samples_hit, samples_total, samples_covered and the
// guard-band count in `stats`, and the time spent filtering in `filter_ms`. Counts one
// `progress` item per row. `moving`: 3D sampling (motion or a lens), as sample_grids.
template <typename T>
Image sample_and_filter_by_bucket_rows(const RasterTarget& target, const CameraT<T>& camera,
                                       const MotionKeys& motion, bool moving,
                                       const GridSet<T>& grids, const RenderOptions& options,
                                       bool moments, int row_height, RenderStats& stats,
                                       double& filter_ms, StageProgress& progress);

}  // namespace reyes::detail
