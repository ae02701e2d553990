#include "reyes/compare/pixel_samples.h"

#include <cmath>

namespace reyes {

void strata_for_spp(int spp, int& sx, int& sy) {
  int x = int(std::floor(std::sqrt(double(spp))));
  while (x > 1 && spp % x != 0) --x;
  sx = x;
  sy = spp / x;
}

}  // namespace reyes
