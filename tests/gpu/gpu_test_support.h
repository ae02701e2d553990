// Helpers of the GPU tests: the skip when no device is present, fixtures, renders on either
// backend through the one entry point, and the image and leaf-set comparisons.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "render_cli.h"
#include "reyes/backend/render.h"

namespace reyes::gpu_test {

#define REYES_REQUIRE_GPU()                                                 \
  do {                                                                      \
    std::string reason;                                                     \
    if (!backend_available(Backend::kGpu, &reason)) GTEST_SKIP() << reason; \
  } while (0)

inline Scene fixture(const std::string& name, const std::string& resolution, int spp = 0) {
  RenderCliOptions o;
  o.quiet = true;
  o.resolution = resolution;
  o.spp = spp;
  // The device machine runs a copy of the tree elsewhere: scripts/gpu run points here.
  const char* dir = std::getenv("REYES_FIXTURES_DIR");
  return load_scene(std::string(dir && *dir ? dir : REYES_FIXTURES_DIR) + "/" + name, o);
}

inline RenderSettings settings_with(Rasterizer r, bool stage_data) {
  RenderSettings s;
  s.rasterizer = r;
  s.keep_stage_data = stage_data;
  return s;
}

inline FrameOutput cpu_render(const Scene& scene, RenderSettings s) {
  s.backend = Backend::kCpu;
  s.gpu = GpuSettings{};
  return render_frame(scene, s);
}

inline FrameOutput gpu_render(const Scene& scene, RenderSettings s, GpuSchedule schedule,
                              uint32_t initial_capacity = 0) {
  s.backend = Backend::kGpu;
  s.gpu.schedule = schedule;
  s.gpu.initial_capacity = initial_capacity;
  return render_frame(scene, s);
}

inline const char* schedule_label(GpuSchedule s) {
  return gpu_schedule_name(s);
}

struct ImageDiff {
  double max_abs = 0, mean_abs = 0;
  double frac_over = 0;  // fraction of pixels with an RGBA difference over 0.02
};

inline ImageDiff image_diff(const Image& a, const Image& b) {
  ImageDiff d;
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.channels, b.channels);
  if (a.data.size() != b.data.size()) return d;
  const int nc = a.channel_count();
  size_t over = 0, n = 0;
  for (size_t p = 0; p < size_t(a.width) * a.height; ++p) {
    bool big = false;
    for (int c = 0; c < 4; ++c) {
      double e = std::fabs(double(a.data[p * nc + c]) - double(b.data[p * nc + c]));
      d.max_abs = std::max(d.max_abs, e);
      d.mean_abs += e;
      ++n;
      big = big || e > 0.02;
    }
    over += big;
  }
  d.mean_abs /= double(std::max<size_t>(n, 1));
  d.frac_over = double(over) / double(std::max<size_t>(size_t(a.width) * a.height, 1));
  return d;
}

inline bool same_leaf(const LeafRecord& a, const LeafRecord& b) {
  return std::memcmp(&a, &b, sizeof(LeafRecord)) == 0;
}

// Leaves present in one set and not the other (by prim id and uv range).
inline size_t leaf_key_differences(const std::vector<LeafRecord>& a,
                                   const std::vector<LeafRecord>& b) {
  using Key = std::tuple<uint32_t, float, float, float, float>;
  std::set<Key> sa, sb;
  for (const LeafRecord& r : a) sa.insert(Key(r.prim_id, r.u0, r.u1, r.v0, r.v1));
  for (const LeafRecord& r : b) sb.insert(Key(r.prim_id, r.u0, r.u1, r.v0, r.v1));
  size_t d = 0;
  for (const Key& k : sa) d += !sb.count(k);
  for (const Key& k : sb) d += !sa.count(k);
  return d;
}

}  // namespace reyes::gpu_test
