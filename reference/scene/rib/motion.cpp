#include "motion.h"

#include <cstdio>

namespace reyes::rib {

glm::dmat4 MovingMatrix::at(double t) const {
  if (!moving()) return keys[0];
  size_t i;
  double w;
  motion_bracket(times, t, i, w);
  if (w == 0) return keys[i];
  if (w == 1) return keys[i + 1];
  return keys[i] * (1.0 - w) + keys[i + 1] * w;
}

MovingMatrix MovingMatrix::inverse() const {
  MovingMatrix out = *this;
  for (glm::dmat4& k : out.keys) k = glm::inverse(k);
  return out;
}

std::string describe_times(const std::vector<double>& times) {
  std::string s = "[";
  for (size_t i = 0; i < times.size(); ++i) {
    char b[32];
    std::snprintf(b, sizeof b, "%s%g", i ? " " : "", times[i]);
    s += b;
  }
  return s + "]";
}

}  // namespace reyes::rib
