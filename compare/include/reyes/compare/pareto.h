// The Pareto front of a speed/accuracy trade: the points no other point beats on both time
// and error. What `reyes sweep` marks on its plots (docs/tradeoffs.md).
#pragma once

#include <cstddef>
#include <vector>

namespace reyes {

struct TradePoint {
  double time = 0;   // lower is better
  double value = 0;  // the error metric
};

// Indices of the points on the front, in increasing time. A point is on it when no other
// point is at least as good in both coordinates and strictly better in one. `lower_is_better`
// is false for metrics where more is better (PSNR, SSIM). Points with a non-finite time, or a
// NaN value, are never on the front (an infinite PSNR, identical images, is the best value).
// Points equal in both coordinates are all on the front.
std::vector<size_t> pareto_front(const std::vector<TradePoint>& points, bool lower_is_better);

}  // namespace reyes
