// `reyes sweep`: measures the speed/accuracy trade of a scene over a grid of settings. A plan
// (the axes, backends, frames and the scene) expands into points; each point is rendered N
// times (median frame time) and compared with a converged reference; points are cached in the
// report directory by a key of everything that decides them, so a rerun after an interruption
// continues where it stopped, and a point that fails is recorded, not fatal. The same plan runs
// in one process or as a Slurm job array (reyes/compare/slurm.h), each job one point.
// See docs/tradeoffs.md.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "reyes/compare/sweep_axes.h"
#include "reyes/compare/sweep_error.h"
#include "reyes/frame/frame_output.h"
#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace reyes {

// Renders a frame (the CLI passes reyes/backend's render_frame; the library links no renderer).
// It throws SweepPointNotApplicable for a setting the backend refuses (precision double on the
// GPU): such a point is listed as not applicable, not as a failure.
struct SweepPointNotApplicable : std::runtime_error {
  using std::runtime_error::runtime_error;
};
using SweepRenderer = std::function<FrameOutput(const Scene&, const RenderSettings&)>;
// One line of progress (the CLI prints it on stderr).
using SweepProgress = std::function<void(const std::string&)>;

struct SweepPoint {
  Backend backend = Backend::kCpu;
  std::vector<std::pair<std::string, std::string>> values;  // (axis, canonical value), table order
  std::string label() const;  // "cpu shading_rate=1 spp=4 raster=bbox"
};

// Every combination of the axes' values, for each backend (backend outermost, then the axes
// in table order, the last one fastest).
std::vector<SweepPoint> expand_sweep(const std::vector<SweepAxisValues>& axes,
                                     const std::vector<Backend>& backends);

struct SweepPlan {
  std::string scene_path;    // absolute
  std::string scene_digest;  // of the scene file's bytes: an edited scene is a new sweep
  std::string overrides;     // the command line's render options as typed (in every cache key)
  nlohmann::json render_options = nlohmann::json::object();  // to rebuild them in a Slurm job
  int frames = 3;
  std::vector<Backend> backends = {Backend::kCpu};
  std::vector<SweepAxisValues> axes;
  std::string reference_file;  // --reference FILE.exr; empty: render the converged reference
  std::vector<SweepPoint> points;
  std::string command;  // the command that reproduces the sweep, for the report
};

nlohmann::json plan_to_json(const SweepPlan& plan);
SweepPlan plan_from_json(const nlohmann::json& j);
void write_plan(const std::string& dir, const SweepPlan& plan);  // DIR/plan.json
SweepPlan read_plan(const std::string& dir);  // throws std::runtime_error saying what is wrong

// FNV-1a 64 of a file's bytes as 16 hex digits; throws when it cannot be read.
std::string file_digest(const std::string& path);

// The converged reference: CPU, double precision, shading rate 0.25, bbox, 256 spp, random
// strategy; the rest as the scene and the command line say.
void apply_reference_settings(Scene& scene, RenderSettings& settings);
std::string reference_settings_text();

// DIR/reference.exr: the cached reference when it was made for this plan, else rendered (or
// read from plan.reference_file, which must match the scene's resolution) and written.
// `cpu_settings` are the command line's settings for the CPU (threads, seed).
Image prepare_reference(const SweepPlan& plan, const Scene& scene,
                        const RenderSettings& cpu_settings, const SweepRenderer& render,
                        const std::string& dir, const SweepProgress& progress);
// The reference of a plan prepared earlier; throws when there is none for this plan.
Image read_prepared_reference(const SweepPlan& plan, const std::string& dir);

struct SweepPointResult {
  SweepPoint point;
  std::string key;      // cache key (16 hex digits): file names points/<key>.*
  std::string status;   // "ok", "failed", "not_applicable" (a setting the backend refuses)
  std::string message;  // why, when not ok
  std::vector<double> frame_ms;
  double median_ms = 0;
  std::string device;
  uint64_t micropolygons = 0, grids = 0, samples_tested = 0, samples_total = 0, samples_covered = 0,
           peak_rss_bytes = 0;
  uint64_t samples_hit = 0;  // sample tests that covered (efficiency = hit / tested)
  PointError error;
  bool cached = false;  // loaded from the report directory, not rendered now
};
nlohmann::json point_to_json(const SweepPointResult& r);
SweepPointResult point_from_json(const nlohmann::json& j);

std::string point_key(const SweepPlan& plan, const SweepPoint& point);

// Whether DIR/points/ holds a result of plan.points[index] that a rerun keeps (its key, and not
// "failed": failures are tried again); the result in `result` when so.
bool cached_sweep_point(const SweepPlan& plan, size_t index, const std::string& dir,
                        SweepPointResult* result = nullptr);

// Renders plan.points[index] (or loads it from DIR/points/ when cached_sweep_point says so),
// writes DIR/points/<key>.json, a thumbnail <key>.png and an error heatmap <key>.heat.png.
// A render that throws, or an image with NaN/Inf, makes a "failed" result, never an exception.
// `base` holds the command line's settings for the point's backend.
SweepPointResult run_sweep_point(const SweepPlan& plan, size_t index, const Scene& scene,
                                 const RenderSettings& base, const Image& reference,
                                 const SweepRenderer& render, const std::string& dir);

// Records plan.points[index] as not applicable, with the reason (the command line gave the
// point's backend a setting it refuses, e.g. --precision double with --backend both).
SweepPointResult record_sweep_point_not_applicable(const SweepPlan& plan, size_t index,
                                                   const std::string& reason,
                                                   const std::string& dir);

// The heatmap's fixed scale: per-pixel max |error| over R G B at or above it is pale yellow,
// the same for every point so their maps compare.
constexpr double kSweepHeatmapScale = 0.1;

// Reads the plan and every point result in DIR, computes the Pareto fronts and writes
// report.json, points.csv and report.html. A point with no result file is listed as
// "missing". Returns report.json's content.
nlohmann::json assemble_sweep_report(const std::string& dir);

}  // namespace reyes
