// Compares a render's samples with a ray cast of the true surface (the oracle tests' analytic or
// library ray casters): coverage away from silhouettes, and depth where the surface faces the
// ray. Shared by the quadric and subdivision oracles.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "reyes/core/fixed_point.h"
#include "reyes/core/records.h"
#include "reyes/core/sampler.h"
#include "reyes/frame/stage_data.h"

namespace oracle_test {

struct CoverageComparison {
  size_t samples = 0, covered = 0;
  size_t interior_mismatch = 0;  // covered by one and not the other, away from any edge
  size_t depth_mismatch = 0;     // relative depth error times incidence cosine over 1e-3
  double worst_depth = 0;        // the largest relative depth error times incidence cosine
};

// `depth_at(rx, ry)` is the camera-space depth of the true surface's first hit on the camera ray
// through raster point (rx, ry), or -1 for a miss; `cosine_at(rx, ry, depth)` the |cosine| of
// that ray and the surface normal there.
//
// Within half a pixel of a silhouette, a boundary or a fold (where the visible layer changes)
// the micropolygons' chords may differ from the curve: a sample counts as an edge sample when a
// ray half a pixel away disagrees about the hit or its depth, and is not compared. A flat
// micropolygon sags below a curved surface by side^2 / (8 R) (about 1e-4 of the depth for sides
// of a pixel 5 units away at 160 px, R >= 0.3), and a ray meets it that much over the cosine of
// its incidence further on: depths agree to 1e-3 over the cosine, floored at 0.1 (grazing
// samples are edge samples).
template <class DepthAt, class CosineAt>
CoverageComparison compare_coverage(const reyes::StageData& d, DepthAt depth_at,
                                    CosineAt cosine_at) {
  CoverageComparison out;
  const int spp = d.info.sampler.strata_x * d.info.sampler.strata_y;
  const double px = 1.0 / reyes::kSubpixel;
  for (int y = 0; y < d.info.height; ++y)
    for (int x = 0; x < d.info.width; ++x)
      for (int s = 0; s < spp; ++s) {
        int32_t sx, sy;
        reyes::sample_position(d.info.sampler, x, y, s, sx, sy);
        const double rx = sx * px, ry = sy * px;
        const reyes::SampleDumpRecord& r = d.samples[size_t((y * d.info.width + x) * spp + s)];
        const bool hit = r.key != reyes::kEmptyKey;
        const double depth = depth_at(rx, ry);
        ++out.samples;
        out.covered += hit;
        bool edge = false;
        for (double o : {-0.5, 0.5})
          for (const double n : {depth_at(rx + o, ry), depth_at(rx, ry + o)})
            edge = edge || (n > 0) != (depth > 0) ||
                   (depth > 0 && std::fabs(n - depth) > 0.02 * depth);
        if (hit != (depth > 0)) {
          if (!edge) ++out.interior_mismatch;
          continue;
        }
        if (!hit || edge) continue;
        const double cosine = cosine_at(rx, ry, depth);
        if (cosine < 0.1) continue;
        const double err = std::fabs(reyes::key_depth(r.key) - depth) / depth;
        out.worst_depth = std::max(out.worst_depth, err * cosine);
        out.depth_mismatch += err * cosine > 1e-3;
      }
  return out;
}

}  // namespace oracle_test
