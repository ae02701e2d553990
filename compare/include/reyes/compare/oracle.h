// The Embree coverage oracle (tier T2, docs/architecture.md; docs/verification.md).
//
// From a dump's micropolygons it builds an Embree 3 scene (robust mode, high build quality) in
// RASTER space: each triangle's vertices are (X/256, Y/256, z), with X, Y exactly the
// fixed-point values the rasterizer used (make_raster_vertex in the dump's precision) and z the
// camera depth, so Embree sees the very triangles the rasterizer saw. It skips what the
// rasterizer skipped (micropolygons with a corner outside the guard band, Sides 1 back-facing
// triangles, zero-area triangles). One ray per sample from (x_s, y_s, 0) along +z with
// tnear = near, tfar = far: the hit distance is the linearly interpolated depth, like the
// rasterizer's. Every sample is classified against the dump's sample buffer.
//
// Mismatches within `edge_band_units` fixed-point units of an edge of an involved triangle are
// counted in the edge band (Embree's float arithmetic cannot decide them); inside the band the
// exact integer fill rule (fixed_point.h) adjudicates: a rasterizer decision that contradicts
// it is a fill-rule violation, which is gated like any mismatch outside the band.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "reyes/frame/image.h"
#include "reyes/frame/stage_data.h"
#include "reyes/scene/scene.h"

namespace reyes {

enum class OracleCategory : uint8_t {
  kAgree = 0,          // same winner (or both empty), depth within tolerance
  kHole = 1,           // rasterizer empty, Embree hit
  kOverCoverage = 2,   // rasterizer hit, Embree miss
  kWrongWinner = 3,    // both hit, different micropolygons, depths differ beyond tolerance
  kDepthMismatch = 4,  // same micropolygon, depth differs beyond tolerance
  kDepthTie = 5,       // different micropolygons at depths equal within tolerance (gated
                       // unless explained: edge band, or both own the sample)
};
constexpr int kOracleCategoryCount = 6;
const char* oracle_category_name(OracleCategory c);

// Per-sample flags stored beside the category.
enum OracleSampleFlags : uint8_t {
  kOracleEdgeBand = 0x10,       // within the edge band of an involved triangle
  kOracleRuleViolation = 0x20,  // the exact fill rule contradicts the rasterizer
};

struct OracleOptions {
  double depth_tolerance = 1e-5;  // relative: |z_r - z_e| <= tol * max(z_r, z_e)
  // Moving frames: how far apart (relative) two surfaces' depths may be for Embree's first hit
  // along the ray and the rasterizer's least screen-interpolated depth to order them differently.
  double moving_order_tolerance = 1e-3;
  int64_t edge_band_units = 2;         // fixed-point units (1/256 px)
  bool keep_sample_categories = true;  // fill OracleResult::sample_flags (maps need it)
  size_t max_examples = 20;            // per category
};

struct OracleExample {
  uint64_t sample;
  int px, py, s;
  OracleCategory category;
  bool edge_band, rule_violation;
  uint32_t raster_grid, raster_mp;  // ~0u when empty
  uint32_t embree_grid, embree_mp, embree_tri;
  float raster_depth, embree_depth;
  double edge_distance_units;  // to the nearest edge of an involved triangle
};

struct OracleResult {
  bool applicable = true;  // false for the nearest rasterizer (no exact coverage to check)
  std::string note;
  int width = 0, height = 0, spp = 0;
  uint64_t samples = 0;
  uint64_t triangles = 0, micropolygons = 0;
  uint64_t skipped_guard_band = 0;  // micropolygons
  uint64_t culled_backfacing = 0;   // triangles (Sides 1)
  uint64_t degenerate = 0;          // zero-area triangles
  int motion_keys = 1;
  bool moving = false;  // motion or a lens: rays at each sample's time from its lens position
  // Per category: all samples, those in the edge band, and edge-band fill-rule violations.
  std::array<uint64_t, kOracleCategoryCount> count{}, edge_band{}, rule_violations{};
  // Samples whose rasterizer winner does not cover them under the exact fill rule, or whose key
  // is not the winner's own key there (checked for every covered sample, whatever Embree says).
  uint64_t illegal_winners = 0;
  // Depth ties outside the edge band: explained where both micropolygons own the sample and
  // the smaller key won (coincident, intersecting or folded surfaces); unexplained (gated)
  // where Embree's triangle does not own it.
  uint64_t ties_overlap = 0, ties_unexplained = 0;
  double max_depth_error_agree = 0;  // largest relative depth difference among agreements
  double build_ms = 0, trace_ms = 0, total_ms = 0;
  std::vector<uint8_t> sample_flags;  // per sample: category | OracleSampleFlags
  std::vector<OracleExample> examples;

  // Mismatches that fail the check: everything outside the edge band plus fill-rule
  // violations inside it; depth ties only when unexplained (see ties_unexplained).
  uint64_t gated_mismatches() const;
  uint64_t gated(OracleCategory c) const;
  bool pass() const { return applicable && gated_mismatches() == 0; }
};

OracleResult run_oracle(const StageData& data, const OracleOptions& options = {});

// Per pixel: channel "category" (the worst category among its samples, as a number;
// edge-band-only pixels get 6, see docs), "mismatches" (samples not agreeing), "gated".
Image oracle_category_image(const OracleResult& result);
// The same as colours (legend in docs/verification.md and oracle_legend()).
std::vector<unsigned char> oracle_category_rgb(const OracleResult& result);
std::string oracle_legend();

nlohmann::json oracle_to_json(const OracleResult& result);
std::string oracle_summary(const OracleResult& result);

// The physical check: Embree on the scene's original Bezier patches, tessellated
// `tessellation` x `tessellation` per patch in raster space (double evaluation, float Embree),
// one ray per sample, against the dump's sample buffer: the geometric error of the Reyes
// approximation.
struct PhysicalOptions {
  int tessellation = 64;
  // Holes: a sample the true surface covers, that the render leaves empty or covers more than
  // this relative depth farther away, with every probe this many pixels around it (and half
  // as far) hitting the true surface within `hole_continuity` relative depth of where the
  // tangent plane at the sample predicts (so no silhouette, fold or boundary is that near).
  double hole_depth_tolerance = 0.01;
  double hole_band_pixels = 1.0;
  double hole_continuity = 0.002;
};

struct PhysicalHole {
  int px, py, sample;
  uint32_t prim;  // the primitive the true surface has there
};

struct PhysicalResult {
  int tessellation = 0;
  uint64_t samples = 0, triangles = 0, skipped_triangles = 0;
  uint64_t raster_covered = 0, physical_covered = 0;
  uint64_t raster_only = 0, physical_only = 0;  // coverage disagreement = their sum
  uint64_t both = 0;
  double depth_rel_mean = 0, depth_rel_max = 0, depth_rel_rms = 0;
  double build_ms = 0, trace_ms = 0;
  uint64_t hole_candidates = 0;  // surface covered, render empty or behind, before the band
  uint64_t holes = 0, holes_uncovered = 0, holes_covered_behind = 0;
  std::vector<PhysicalHole> hole_samples;  // the first 64, in pixel order
  uint64_t coverage_disagreement() const { return raster_only + physical_only; }
};

PhysicalResult run_physical_check(const Scene& scene, const StageData& data,
                                  const PhysicalOptions& options = {});
nlohmann::json physical_to_json(const PhysicalResult& result);

}  // namespace reyes
