// Per-stage counts and times of one frame (`--stats FILE.json`).
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace reyes {

struct RenderStats {
  uint64_t patches_in = 0;
  uint64_t bound_tests = 0;
  uint64_t splits = 0;
  uint64_t eye_splits = 0;
  uint64_t culled_frustum = 0;
  uint64_t culled_backface = 0;
  uint64_t eye_split_dropped = 0;
  uint64_t forced_dice = 0;
  uint64_t grids = 0;
  uint64_t vertices = 0;
  uint64_t micropolygons = 0;
  // Grid vertices displaced farther than their primitive's displacementbound (the bound cull
  // and split used: what moved out may be missing from the image).
  uint64_t displaced_outside_bound = 0;
  uint64_t micropolygons_outside_guard_band = 0;
  uint64_t samples_tested = 0;  // (micropolygon, sample) coverage tests
  uint64_t samples_hit = 0;     // tests that covered: hit / tested is the sample-test efficiency
  uint64_t samples_total = 0;
  uint64_t samples_covered = 0;
  uint32_t max_split_depth = 0;
  std::map<std::string, double> stage_ms;  // bound_split, dice, shade, sample, resolve, filter
  double total_ms = 0;
  uint64_t peak_rss_bytes = 0;
  // The backend's own account: the device it ran on ("cpu: N threads" or the GPU's name), its
  // frame time (GPU: CUDA events from patches on the device to the image on the device;
  // CPU: total_ms), and its counters (GPU: per-procedure counts, queue high-water marks).
  std::string device;
  double frame_ms = 0;
  std::map<std::string, uint64_t> counters;
};

// The share of the rasterizer's sample tests that found coverage (0 when none was tested).
inline double sample_test_efficiency(const RenderStats& s) {
  return s.samples_tested ? double(s.samples_hit) / double(s.samples_tested) : 0.0;
}

}  // namespace reyes
