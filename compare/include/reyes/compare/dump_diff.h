// Stage-by-stage comparison of two dumps (tier T1, docs/architecture.md; docs/verification.md).
// Leaves are matched by key (prim id, uv range); a divergent subtree is compared by the uv area
// it covers and explained only when the split decision at its root was within float error of
// its threshold. Grids of matched leaves are compared vertex by vertex (ULPs in the dumps'
// precision, absolute; relative when one dump is float and the other double), colours with a
// tolerance. Samples: coverage and winner exact (winners compared as leaf key + micropolygon,
// since grid indices are per dump), depth in ULPs, colour with a tolerance.
//
// Two implementations whose arithmetic differs (FMA contraction, float against double) are
// compared under the forward error model instead (error_bounds.h; docs/verification.md
// section 7): a difference within the sum of both sides' bounds is explained, beyond it a
// failure; float against double, the bound must contain the measured error everywhere.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "reyes/compare/error_bounds.h"
#include "reyes/frame/image.h"
#include "reyes/frame/stage_data.h"

namespace reyes {

// Exit statuses of `reyes dump-diff` (3: unreadable input).
enum class DumpDiffStatus : int { kEqual = 0, kExplained = 1, kFail = 2 };
const char* dump_diff_status_name(DumpDiffStatus s);

// How grids and samples are compared: ULPs and tolerances (two strict-arithmetic builds, which
// should agree bit for bit) or the forward error model (anything else). kAuto picks the model
// when either dump was rendered with contracted arithmetic (info.json "arithmetic") or the
// precisions differ, ULPs otherwise.
enum class DiffModel { kAuto, kUlps, kBound };

struct DumpDiffOptions {
  DiffModel model = DiffModel::kAuto;
  // The scene both dumps were rendered from: the model's operands (needed for kBound).
  const Scene* scene = nullptr;
  // The two renders' images (optional): under the model, their pixels are compared with what
  // the filter makes of the sample buffers' differences.
  const Image* image_a = nullptr;
  const Image* image_b = nullptr;
  double normal_threshold = kIllConditionedAngle;  // a larger normal bound is ill-conditioned
  double color_tolerance = 1e-4;                   // absolute, per channel (Ci and sample colours)
  int64_t max_ulps = 4;                            // grid P and N, in the dumps' precision
  int64_t max_depth_ulps = 4;                      // sample depth (always float)
  double threshold_relative = 1e-5;                // "within float error" of a split threshold
  double mixed_precision_relative = 1e-3;  // float vs double: largest relative P/N error allowed
  size_t max_examples = 20;
};

// A connected set of leaves present on one side only (same prim, overlapping uv ranges).
struct LeafRegion {
  uint32_t prim_id = 0;
  float u0 = 1, u1 = 0, v0 = 1, v1 = 0;  // bounding uv box
  double area_a = 0, area_b = 0;         // uv area covered by its leaves on each side
  int leaves_a = 0, leaves_b = 0;
  bool explained = false;
  std::string reason;
};

struct LeafStageDiff {
  uint64_t leaves_a = 0, leaves_b = 0, matched = 0, only_a = 0, only_b = 0;
  uint64_t outcome_mismatch = 0;    // matched key, different outcome
  uint64_t field_mismatch = 0;      // matched key, different depth, eye splits, dice rate, forced
  uint64_t metric_differences = 0;  // matched, metric_u/metric_v bits differ (informational)
  std::vector<LeafRegion> regions;
  uint64_t regions_explained = 0, regions_failed = 0;
  std::vector<std::string> examples;
  DumpDiffStatus status = DumpDiffStatus::kEqual;
};

struct GridStageDiff {
  bool mixed_precision = false;
  uint64_t grids_compared = 0;
  uint64_t missing_grids = 0;       // matched diced leaf with a grid on one side only
  uint64_t dice_rate_mismatch = 0;  // nu/nv differ
  uint64_t flags_mismatch = 0;      // Sides 1 / flipped-normal flags differ
  uint64_t vertices_compared = 0;
  uint64_t p_differ = 0, n_differ = 0, uv_differ = 0;  // vertices with any difference
  uint64_t p_over = 0, n_over = 0;                     // beyond max_ulps (or the relative bound)
  int64_t max_p_ulps = 0, max_n_ulps = 0;
  double max_p_abs = 0, max_n_abs = 0, max_p_rel = 0, max_n_rel = 0;
  uint64_t color_differ = 0, color_over = 0;
  double max_color_abs = 0;
  uint64_t opacity_differ = 0, opacity_over = 0;  // Oi, with the colour tolerance
  std::vector<std::string> examples;
  DumpDiffStatus status = DumpDiffStatus::kEqual;
};

enum class SampleDiffCategory : uint8_t {
  kEqual = 0,
  kColor = 1,     // same winner and depth, colour differs
  kDepth = 2,     // same winner, depth differs
  kWinner = 3,    // both covered, different winners (or the same one under another id)
  kCoverage = 4,  // covered on one side only
};

struct SampleStageDiff {
  bool comparable = true;
  uint64_t samples = 0;
  uint64_t coverage_a_only = 0, coverage_b_only = 0, winner_differ = 0;
  uint64_t id_differ = 0;  // same winner, but the key's micropolygon id differs
  uint64_t depth_differ = 0, depth_over = 0, color_differ = 0, color_over = 0;
  int64_t max_depth_ulps = 0;
  double max_color_abs = 0;
  uint64_t explained = 0, failed = 0;  // over the differing samples
  // Same winner and depth, colour within the tolerance: counts as equal (the pass rule of
  // docs/architecture.md), reported for information.
  uint64_t within_tolerance = 0;
  std::vector<std::string> examples;
  DumpDiffStatus status = DumpDiffStatus::kEqual;
};

// One quantity under the error model: values compared, those that differ and those beyond the
// sum of both sides' bounds; the ratio |A - B| / (bound A + bound B) over the differing values
// (its largest, where, and its median: how tight the bound is).
struct ModelQuantity {
  uint64_t compared = 0, differ = 0, beyond = 0;
  uint64_t ill_conditioned = 0;  // not gated: a corner or the vertex is ill-conditioned
  double max_ratio = 0, median_ratio = 0, max_abs = 0;
  std::string worst;          // where the largest ratio is
  std::vector<float> ratios;  // (working storage for the median)
};

struct ModelDiff {
  bool active = false;
  // "bound": two float implementations, beyond the summed bounds is a failure; "containment":
  // float against double, a measured error beyond the float's bound is a bug in the bound.
  std::string mode;
  double normal_threshold = 0;
  ModelQuantity P, P_later, N, Ci, raster, depth, sample_color;
  ModelQuantity pixel;     // filtered image channels R G B A, when both images were given
  std::string pixel_note;  // why the pixels were not compared, if they were given and not
  uint64_t vertices = 0, ill_conditioned_vertices = 0;
  uint64_t ill_by_reason[4] = {0, 0, 0, 0};  // collapsed edge, conditioning, grazing, fallback
  std::vector<std::string> ill_examples;     // where: leaf, vertex, raster position, reason
  uint64_t parameters_differ = 0;            // containment: vertices at other (u, v), skipped
  uint64_t winner_by_depth = 0;     // winners differ, depths within their bounds of each other
  uint64_t winner_by_coverage = 0;  // the nearer winner's coverage may change (a corner's snap)
  uint64_t coverage_by_snap = 0;    // covered on one side only, the coverage may change
  uint64_t unexplained = 0;         // sample changes the model does not explain
};

struct DumpDiffResult {
  std::vector<std::string> info_differences;  // FrameInfo fields that differ
  ModelDiff model;                            // when the error model compared grids and samples
  bool incomparable = false;                  // sizes differ: sample stage not compared
  LeafStageDiff leaves;
  GridStageDiff grids;
  SampleStageDiff samples;
  int width = 0, height = 0, spp = 0;
  // Per pixel: differing samples, failed (unexplained) ones, worst SampleDiffCategory.
  std::vector<uint16_t> map_count, map_failed;
  std::vector<uint8_t> map_category;
  DumpDiffStatus status = DumpDiffStatus::kEqual;
  int exit_status() const { return int(status); }
};

DumpDiffResult diff_dumps(const StageData& a, const StageData& b,
                          const DumpDiffOptions& options = {});

// The comparison `options.model` resolves to for these two dumps (never kAuto).
DiffModel resolve_diff_model(const DumpDiffOptions& options, const FrameInfo& a,
                             const FrameInfo& b);

// ULP distance between two values in the given precision (float when `as_float`).
int64_t ulp_distance(double a, double b, bool as_float);

// Channels "count", "failed", "category" (SampleDiffCategory), one value per pixel.
Image dump_diff_map(const DumpDiffResult& r);
std::string dump_diff_summary(const DumpDiffResult& r, const std::string& name_a = "A",
                              const std::string& name_b = "B");
nlohmann::json dump_diff_to_json(const DumpDiffResult& r);
// The "model" object of dump_diff_to_json (the JSON names of docs/verification.md 7.3).
nlohmann::json dump_diff_model_json(const ModelDiff& m);

}  // namespace reyes
