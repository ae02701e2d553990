// Structural similarity (Wang, Bovik, Sheikh, Simoncelli 2004, "Image quality assessment: from
// error visibility to structural similarity"): the sweep's perceptual error metric.
#pragma once

#include <string>
#include <vector>

#include "reyes/frame/image.h"

namespace reyes {

struct SsimOptions {
  int window = 11;     // Gaussian window, window x window pixels
  double sigma = 1.5;  // its standard deviation in pixels
  double k1 = 0.01, k2 = 0.03;
  double dynamic_range = 1.0;  // L; values are clamped to [0, L] first
};

// Mean SSIM over every window position fully inside the image, averaged over `channels`
// (each must be in both images, which must have equal sizes; throws std::invalid_argument
// otherwise). An image smaller than the window uses a window of its smaller side (odd).
// 1 for identical images.
double ssim(const Image& test, const Image& reference, const std::vector<std::string>& channels,
            const SsimOptions& options = {});

}  // namespace reyes
