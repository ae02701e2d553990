// The records that flow between stages and that dumps hold (docs/architecture.md, the stage
// contract). Plain data, shared by the reference and the GPU renderer.
#pragma once

#include <cstdint>

#include "reyes/core/bezier.h"
#include "reyes/core/hash.h"

namespace reyes {

enum class LeafOutcome : uint8_t {
  kDiced = 0,
  kCulledFrustum = 1,    // outside the screen (with filter padding) or the near/far range
  kCulledBackface = 2,   // Sides 1 and every micropolygon of its grid faces away
  kEyeSplitDropped = 3,  // still crossed the near plane after the eyesplits limit
};

// A patch on its way through Bound/Split: a dyadic piece [u0,u1]x[v0,v1] of primitive prim_id,
// with its control points at each of the frame's K motion keys (K = 1: nothing moves; every key
// is split the same way, so the split tree does not depend on K).
template <typename T, int K = 1>
struct PatchItem {
  BezierPatch<T> keys[K];
  uint32_t prim_id;
  float u0, u1, v0, v1;
  uint16_t depth;       // splits so far (eye splits included)
  uint16_t eye_splits;  // eye splits so far
  // Crack-free dicing (reyes/core/crack_free.h): each edge's level, bottom right top left;
  // zero when the frame dices each leaf on its own.
  int8_t edge_level[4];
};

// One leaf of the split tree. The uv range is dyadic, so it is exact in float.
struct LeafRecord {
  uint32_t prim_id;
  float u0, u1, v0, v1;
  uint16_t depth;
  uint8_t eye_splits;
  uint8_t outcome;  // LeafOutcome
  uint16_t nu, nv;  // dice rate (micropolygons along u and v); 0 when not diced
  uint16_t forced;  // 1 when diced at the split-depth limit with a clamped rate
  uint16_t reserved;
  float metric_u, metric_v;  // projected control-polygon length / sqrt(shading rate)
};

// Canonical order: prim id, then uv range (docs/architecture.md).
REYES_HDI bool leaf_less(const LeafRecord& a, const LeafRecord& b) {
  if (a.prim_id != b.prim_id) return a.prim_id < b.prim_id;
  if (a.u0 != b.u0) return a.u0 < b.u0;
  if (a.v0 != b.v0) return a.v0 < b.v0;
  if (a.u1 != b.u1) return a.u1 < b.u1;
  return a.v1 < b.v1;
}

REYES_HDI uint32_t float_bits(float f) {
  union {
    float f;
    uint32_t u;
  } c;
  c.f = f;
  return c.u;
}

REYES_HDI float bits_float(uint32_t u) {
  union {
    float f;
    uint32_t u;
  } c;
  c.u = u;
  return c.f;
}

// A schedule-independent id for a leaf: a hash of its key. Micropolygon ids derive from it,
// so ties in depth break the same way whatever order grids are sampled in.
REYES_HDI uint32_t leaf_hash(uint32_t prim_id, float u0, float u1, float v0, float v1) {
  return hash5(prim_id, float_bits(u0), float_bits(u1), float_bits(v0), float_bits(v1));
}

REYES_HDI uint32_t micropolygon_id(uint32_t leaf_hash_value, uint32_t mp_index) {
  return hash_combine(leaf_hash_value, mp_index);
}

// Visibility key: depth (a positive float, so its bits order like the value) above the id.
// The minimum key is the visible sample; equal depths break by id, never by arrival order.
REYES_HDI uint64_t visibility_key(float depth, uint32_t id) {
  return (uint64_t(float_bits(depth)) << 32) | uint64_t(id);
}
constexpr uint64_t kEmptyKey = ~uint64_t(0);
REYES_HDI float key_depth(uint64_t key) {
  return bits_float(uint32_t(key >> 32));
}

}  // namespace reyes
