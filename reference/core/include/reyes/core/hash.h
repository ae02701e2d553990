// Counter-based hashing: every random number in the renderer is a pure function of
// (pixel, sample index, seed, dimension), identical on the host and the device.
#pragma once

#include <cstdint>

#include "reyes/core/hd.h"

namespace reyes {

// A 32-bit integer finalizer with low avalanche bias (the published "lowbias32" constants).
REYES_HDI uint32_t hash_u32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

// Order matters: combine(a, b) != combine(b, a), so (px, py) and (py, px) draw differently.
REYES_HDI uint32_t hash_combine(uint32_t h, uint32_t v) {
  return hash_u32(h * 0x9e3779b1u + hash_u32(v + 0x7f4a7c15u));
}

REYES_HDI uint32_t hash5(uint32_t a, uint32_t b, uint32_t c, uint32_t d, uint32_t e) {
  return hash_combine(hash_combine(hash_combine(hash_combine(hash_u32(a), b), c), d), e);
}

// Uniform in [0, 1) with 24 bits: exactly representable in float.
REYES_HDI float unit_float(uint32_t h) {
  return float(h >> 8) * (1.0f / 16777216.0f);
}

}  // namespace reyes
