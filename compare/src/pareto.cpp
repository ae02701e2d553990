#include "reyes/compare/pareto.h"

#include <algorithm>
#include <cmath>

namespace reyes {

std::vector<size_t> pareto_front(const std::vector<TradePoint>& points, bool lower_is_better) {
  // Sort by time, then by value best first; sweep keeping the best value seen so far: a point
  // is on the front when its value beats every faster point's (ties in both coordinates kept).
  std::vector<size_t> order;
  for (size_t i = 0; i < points.size(); ++i)
    if (std::isfinite(points[i].time) && !std::isnan(points[i].value)) order.push_back(i);
  const auto better = [lower_is_better](double a, double b) {
    return lower_is_better ? a < b : a > b;
  };
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (points[a].time != points[b].time) return points[a].time < points[b].time;
    return better(points[a].value, points[b].value);
  });
  std::vector<size_t> front;
  for (size_t i : order) {
    if (front.empty()) {
      front.push_back(i);
      continue;
    }
    const TradePoint& last = points[front.back()];
    const TradePoint& p = points[i];
    if (better(p.value, last.value) || (p.value == last.value && p.time == last.time))
      front.push_back(i);
  }
  return front;
}

}  // namespace reyes
