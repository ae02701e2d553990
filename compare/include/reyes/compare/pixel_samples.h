// Samples per pixel as the strata the sampler takes (PixelSamples x y): one rule for the
// command line's --spp and the sweep's spp axis, so the same N always means the same pattern.
#pragma once

namespace reyes {

// The most square factorisation of `spp` (16 -> 4 x 4, 8 -> 2 x 4, 7 -> 1 x 7).
void strata_for_spp(int spp, int& strata_x, int& strata_y);

}  // namespace reyes
