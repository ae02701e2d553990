// The Pareto front of a speed/accuracy trade, checked on points worked out by hand.
#include "reyes/compare/pareto.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

using reyes::pareto_front;
using reyes::TradePoint;

namespace {

const double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(ParetoFront, HandCheckedLowerIsBetter) {
  // (time, error):  0 (1, 0.5)  fastest: on the front
  //                 1 (2, 0.6)  slower and worse than 0: dominated
  //                 2 (3, 0.2)  better than every faster point: on
  //                 3 (3, 0.3)  same time as 2, worse: dominated
  //                 4 (5, 0.2)  slower than 2 and only as good: dominated
  //                 5 (8, 0.05) on
  //                 6 (9, 0.05) dominated by 5
  //                 7 (10, 0.01) on
  const std::vector<TradePoint> p = {{1, 0.5}, {2, 0.6},  {3, 0.2},  {3, 0.3},
                                     {5, 0.2}, {8, 0.05}, {9, 0.05}, {10, 0.01}};
  EXPECT_EQ(pareto_front(p, true), (std::vector<size_t>{0, 2, 5, 7}));
}

TEST(ParetoFront, HigherIsBetterReversesTheValueOrder) {
  // PSNR-like: 0 (1, 30) on; 1 (2, 28) dominated; 2 (4, 40) on; 3 (3, 35) on (faster than 2);
  // 4 (6, +inf) identical images, the best value: on.
  const std::vector<TradePoint> p = {{1, 30}, {2, 28}, {4, 40}, {3, 35}, {6, kInf}};
  EXPECT_EQ(pareto_front(p, false), (std::vector<size_t>{0, 3, 2, 4}));
  // The same points read as lower-is-better: only the fastest, 0, and 1 (28 < 30) survive.
  EXPECT_EQ(pareto_front(p, true), (std::vector<size_t>{0, 1}));
}

TEST(ParetoFront, TiesAndUnmeasurablePoints) {
  // Two identical points are both on the front; a NaN error or an infinite time never is.
  const std::vector<TradePoint> p = {{2, 0.1}, {2, 0.1}, {1, kNaN}, {kInf, 0.0}, {3, 0.05}};
  EXPECT_EQ(pareto_front(p, true), (std::vector<size_t>{0, 1, 4}));
  EXPECT_TRUE(pareto_front({}, true).empty());
}

// Brute force: a point is on the front iff no other point dominates it (the definition).
TEST(ParetoFront, AgreesWithTheDefinitionOnRandomPoints) {
  uint32_t seed = 12345;
  const auto next = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return double(seed >> 8) / double(1u << 24);
  };
  for (int round = 0; round < 50; ++round) {
    std::vector<TradePoint> p(20);
    for (TradePoint& t : p) t = {std::floor(next() * 8), std::floor(next() * 8)};  // many ties
    const std::vector<size_t> front = pareto_front(p, true);
    for (size_t i = 0; i < p.size(); ++i) {
      bool dominated = false;
      for (size_t j = 0; j < p.size(); ++j)
        dominated = dominated || (p[j].time <= p[i].time && p[j].value <= p[i].value &&
                                  (p[j].time < p[i].time || p[j].value < p[i].value));
      const bool on = std::find(front.begin(), front.end(), i) != front.end();
      EXPECT_EQ(on, !dominated) << "round " << round << " point " << i;
    }
    for (size_t k = 1; k < front.size(); ++k) EXPECT_LE(p[front[k - 1]].time, p[front[k]].time);
  }
}

}  // namespace
