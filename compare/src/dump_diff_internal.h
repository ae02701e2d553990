// Pieces of dump-diff shared by its ULP comparison (dump_diff.cpp) and its error-model
// comparison (dump_diff_model.cpp); not a public interface.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "reyes/compare/dump_diff.h"
#include "reyes/compare/error_bounds.h"
#include "reyes/core/records.h"

namespace reyes::dump_diff_detail {

using LeafKey = std::tuple<uint32_t, float, float, float, float>;
inline LeafKey key_of(const LeafRecord& l) {
  return {l.prim_id, l.u0, l.u1, l.v0, l.v1};
}

inline DumpDiffStatus worst(DumpDiffStatus a, DumpDiffStatus b) {
  return int(a) > int(b) ? a : b;
}

inline std::string leaf_name(const LeafRecord& l) {
  char b[160];
  std::snprintf(b, sizeof b, "prim %u [%g,%g]x[%g,%g]", l.prim_id, double(l.u0), double(l.u1),
                double(l.v0), double(l.v1));
  return b;
}

inline void add_example(std::vector<std::string>& v, size_t max, const std::string& s) {
  if (v.size() < max) v.push_back(s);
}

// Which grid of each dump belongs to each matched leaf, and how it compares.
struct GridMatch {
  std::vector<char> differs_a, differs_b;  // 0 identical, 1 within tolerance, 2 beyond
};

// Component c of vertex v: which 0 is P, 1 is N, 2 + k is P at motion key k + 1.
inline double vertex_value(const StageData& d, int which, size_t v, int c) {
  if (which == 0) return d.P[v * 3 + size_t(c)];
  if (which == 1) return d.N[v * 3 + size_t(c)];
  const size_t vertices = d.P.size() / 3;
  return d.P_later[(size_t(which - 2) * vertices + v) * 3 + size_t(c)];
}

// Counts one compared value; `where` is only called for a new largest ratio.
template <typename Where>
inline bool note(ModelQuantity& q, double diff, double bound, Where&& where) {
  ++q.compared;
  if (diff == 0) return false;
  ++q.differ;
  if (std::isnan(diff)) diff = INFINITY;
  q.max_abs = std::max(q.max_abs, diff);
  const double ratio = bound > 0 ? diff / bound : INFINITY;
  q.ratios.push_back(float(ratio));
  if (ratio > q.max_ratio) {
    q.max_ratio = ratio;
    q.worst = where();
  }
  const bool beyond = !(diff <= bound);
  q.beyond += beyond;
  return beyond;
}

inline void finish(ModelQuantity& q) {
  if (!q.ratios.empty()) {
    auto mid = q.ratios.begin() + std::ptrdiff_t(q.ratios.size() / 2);
    std::nth_element(q.ratios.begin(), mid, q.ratios.end());
    q.median_ratio = *mid;
  }
  q.ratios.clear();
  q.ratios.shrink_to_fit();
}

// The grids of the leaves both dumps have, as (grid in A, grid in B) pairs; a diced leaf with a
// grid on one side only is counted and named in `g`.
std::vector<std::pair<size_t, size_t>> matched_grids(const StageData& a, const StageData& b,
                                                     const std::map<LeafKey, size_t>& kb,
                                                     const DumpDiffOptions& opt, GridStageDiff& g);

// Checks the sample buffers can be compared sample by sample (else marks the stage failed and
// returns false) and sizes the per-pixel map.
bool start_sample_stage(const StageData& a, const StageData& b, const DumpDiffOptions& opt,
                        DumpDiffResult& r);
// Counts one differing sample in its stage and the map, with an example.
void record_sample(DumpDiffResult& r, const DumpDiffOptions& opt, size_t sample,
                   SampleDiffCategory cat, bool fail, bool tolerated);

// The error-model comparison of grids and samples (dump_diff_model.cpp). `region_a/b`: the
// divergent leaf region of each leaf (-1: matched).
void diff_grids_model(const StageData& a, const StageData& b, const DumpDiffOptions& opt,
                      const std::map<LeafKey, size_t>& kb, const DumpBounds& ba,
                      const DumpBounds& bb, DumpDiffResult& r);
void diff_samples_model(const StageData& a, const StageData& b, const DumpDiffOptions& opt,
                        const std::vector<int>& region_a, const std::vector<int>& region_b,
                        const DumpBounds& ba, const DumpBounds& bb, DumpDiffResult& r);
// The filter stage: each image's pixels within what the filter makes of the sample buffers'
// differences (pixel_bounds.cpp).
void diff_pixels_model(const StageData& a, const StageData& b, const Image& ia, const Image& ib,
                       const Scene& scene, DumpDiffResult& r);

}  // namespace reyes::dump_diff_detail
