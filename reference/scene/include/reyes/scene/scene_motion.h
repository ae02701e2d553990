// Motion in the scene model: a primitive's patch at any time of its motion keys (linear in the
// control points between keys, clamped outside them), and unions of key times. The RIB reader
// and the frame setup both use these, so motion means one thing.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "reyes/core/bezier.h"

namespace reyes {

// The key interval [times[i], times[i+1]] holding t (clamped) and the weight of key i+1.
inline void motion_bracket(const std::vector<double>& times, double t, size_t& i, double& w) {
  i = 0;
  w = 0;
  if (times.size() < 2 || !(t > times.front())) return;
  if (!(t < times.back())) {
    i = times.size() - 2;
    w = 1;
    return;
  }
  while (i + 2 < times.size() && !(t < times[i + 1])) ++i;
  w = (t - times[i]) / (times[i + 1] - times[i]);
}

// The patch at time t of one given at key times (ascending).
inline BezierPatch<double> patch_at(const std::vector<double>& times,
                                    const std::vector<BezierPatch<double>>& keys, double t) {
  if (keys.size() == 1) return keys[0];
  size_t i;
  double w;
  motion_bracket(times, t, i, w);
  if (w == 0) return keys[i];
  if (w == 1) return keys[i + 1];
  BezierPatch<double> p;
  for (int k = 0; k < 16; ++k) p.p[k] = keys[i].p[k] * (1.0 - w) + keys[i + 1].p[k] * w;
  return p;
}

// Ascending, distinct union of key times.
inline std::vector<double> union_of_times(const std::vector<double>& a,
                                          const std::vector<double>& b) {
  std::vector<double> u = a;
  u.insert(u.end(), b.begin(), b.end());
  std::sort(u.begin(), u.end());
  u.erase(std::unique(u.begin(), u.end()), u.end());
  return u;
}

}  // namespace reyes
