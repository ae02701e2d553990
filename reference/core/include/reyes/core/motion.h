// Motion of a frame: K keys (K in {1, 2, 4}, a compile-time count) at times over the shutter,
// normalized to [0, 1]; positions move linearly in camera space between consecutive keys. A
// scene whose motion has fewer distinct keys repeats its last key (a zero-length segment is
// never interpolated across), so every primitive of a frame has the same K.
#pragma once

#include "reyes/core/hd.h"
#include "reyes/core/rounded.h"
#include "reyes/core/vec.h"

namespace reyes {

constexpr int kMaxMotionKeys = 4;

struct MotionKeys {
  int count = 1;                              // distinct keys; 1: nothing moves
  float time[kMaxMotionKeys] = {0, 1, 1, 1};  // ascending, in [0, 1]
};

// The compiled key count that holds `count` keys: 1, 2 or 4.
REYES_HDI int motion_key_slots(int count) {
  return count <= 1 ? 1 : (count == 2 ? 2 : 4);
}

// The segment [time[i], time[i+1]] holding t (clamped to the keys' range) and the weight of
// key i+1 in it.
REYES_HDI void motion_segment(const MotionKeys& m, float t, int& i, float& w) {
  i = 0;
  w = 0.0f;
  if (m.count <= 1 || !(t > m.time[0])) return;
  if (!(t < m.time[m.count - 1])) {
    i = m.count - 2;
    w = 1.0f;
    return;
  }
  while (i + 2 < m.count && !(t < m.time[i + 1])) ++i;
  const float span = m.time[i + 1] - m.time[i];
  w = span > 0.0f ? (t - m.time[i]) / span : 0.0f;
}

// Position at the segment found by motion_segment, from a corner's K per-key positions. The
// segment's keys are picked by compile-time indices, so on the device the keys stay in
// registers (an index known only at run time puts the array in local memory).
template <int K, typename T>
REYES_HDI Vec3<T> interpolate_keys(const Vec3<T> (&keys)[K], int i, float w) {
  Vec3<T> a = keys[0], b = keys[K > 1 ? 1 : 0];
  for (int k = 1; k + 1 < K; ++k)
    if (k == i) a = keys[k], b = keys[k + 1];
  if (w == 0.0f) return a;
  const T wt = T(w);
  return Vec3<T>(a.x + mul_rn(b.x - a.x, wt), a.y + mul_rn(b.y - a.y, wt),
                 a.z + mul_rn(b.z - a.z, wt));
}

}  // namespace reyes
