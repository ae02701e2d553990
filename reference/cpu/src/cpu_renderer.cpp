// Drives the CPU reference stages for one frame and gathers what they produced.
#include "reyes/cpu/cpu_renderer.h"

#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <chrono>
#include <cmath>

#include "bucket_rows.h"
#include "filter.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/frame/resource_limits.h"
#include "stages.h"

namespace reyes {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// How this build of the reference rounds (FrameInfo::arithmetic): the verification build turns
// contraction off; otherwise a compiler targeting FMA may fuse a * b + c (GCC does by default
// with -ffp-contract=fast, the CPU stand-in for the GPU's arithmetic).
const char* host_arithmetic() {
#if defined(REYES_HOST_STRICT_FP) || !defined(__FMA__)
  return "strict";
#else
  return "contracted";
#endif
}

template <typename T>
void copy_stage_data(const Scene& scene, const RenderSettings& settings,
                     const std::vector<LeafRecord>& leaves, const detail::GridSet<T>& grids,
                     const detail::SampleBuffers& buffers, FrameOutput& out) {
  StageData& sd = out.stages;
  sd.info = frame_info_for(scene, settings);
  sd.info.arithmetic = host_arithmetic();
  sd.leaves = leaves;
  sd.grids = grids.headers;
  const size_t nv = grids.P.size();
  sd.P.resize(nv * 3);
  sd.N.resize(nv * 3);
  sd.Ci.resize(nv * 3);
  sd.Oi.assign(nv * 3, 1.0f);
  for (size_t i = 0; i < nv; ++i)
    for (int c = 0; c < 3; ++c) {
      sd.P[i * 3 + c] = double(grids.P[i][c]);
      sd.N[i * 3 + c] = double(grids.N[i][c]);
      sd.Ci[i * 3 + c] = float(grids.Ci[i][c]);
    }
  sd.P_later.resize(grids.P_later.size() * 3);
  for (size_t i = 0; i < grids.P_later.size(); ++i)
    for (int c = 0; c < 3; ++c) sd.P_later[i * 3 + c] = double(grids.P_later[i][c]);
  sd.u.assign(grids.u.begin(), grids.u.end());
  sd.v.assign(grids.v.begin(), grids.v.end());
  const size_t ns = buffers.keys.size();
  sd.samples.resize(ns);
  for (size_t i = 0; i < ns; ++i) {
    SampleDumpRecord& r = sd.samples[i];
    r.key = buffers.keys[i];
    r.grid = buffers.winner_grid[i];
    r.mp = buffers.winner_mp[i];
    for (int c = 0; c < 3; ++c) r.color[c] = buffers.color[i * 3 + c];
  }
}

template <typename T, int K>
FrameOutput render_keyed(const Scene& scene, const RenderSettings& settings,
                         const FrameMotion& motion) {
  FrameOutput out;
  RenderStats& stats = out.stats;
  const auto t_frame = Clock::now();
  const RenderOptions& options = scene.options;
  const CameraT<T> camera = options.camera.as<T>();

  auto t0 = Clock::now();
  detail::SplitResult<T, K> split;
  {
    StageProgress progress(settings.progress, "bound/split", scene.primitives.size());
    split = detail::bound_and_split<T, K>(scene, motion, split_params_for<T>(options),
                                          work_item_limit_for(settings), stats, progress);
  }
  stats.stage_ms["bound_split"] = ms_since(t0);

  t0 = Clock::now();
  detail::GridSet<T> grids;
  {
    StageProgress progress(settings.progress, "dice", split.diced.size());
    grids = detail::dice_grids(scene, split, stats, progress);
  }
  if (!motion.sampled_3d()) detail::cull_backfacing_grids(camera, grids, split.leaves, stats);
  stats.stage_ms["dice"] = ms_since(t0);
  stats.grids = grids.headers.size();
  stats.vertices = grids.P.size();
  for (const GridHeader& h : grids.headers) stats.micropolygons += uint64_t(h.nu) * h.nv;

  t0 = Clock::now();
  {
    StageProgress progress(settings.progress, "shade", grids.headers.size());
    detail::shade_grids(scene, grids, progress);
  }
  stats.stage_ms["shade"] = ms_since(t0);

  t0 = Clock::now();
  RasterTarget target = raster_target_for(scene, settings);
  if (!settings.keep_stage_data) {
    // Frames without stage data (a dump holds every sample anyway): bucket rows, so the sample
    // buffers stay a few rows deep (bucket_rows.h).
    double filter_ms = 0;
    const int row_height = bucket_row_height(options, motion);
    {
      StageProgress progress(settings.progress, "sample+filter (bucket rows)",
                             uint64_t((target.height + row_height - 1) / row_height));
      out.image = detail::sample_and_filter_by_bucket_rows(
          target, camera, motion.keys, motion.sampled_3d(), grids, options, settings.moments,
          row_height, stats, filter_ms, progress);
    }
    stats.stage_ms["sample"] = ms_since(t0) - filter_ms;
    stats.stage_ms["filter"] = filter_ms;
    stats.total_ms = ms_since(t_frame);
    stats.peak_rss_bytes = peak_rss_bytes();
    return out;
  }
  std::vector<int32_t> sample_xy;
  std::vector<float> time_lens;
  std::vector<uint16_t> time_strata;
  detail::SampleBuffers buffers;
  {
    // The stage starts with the sample positions: a terminal should not sit still meanwhile.
    StageProgress progress(settings.progress, "sample", 2 * grids.headers.size());
    sample_xy = sample_table(target.width, target.height, target.sampler);
    target.sample_xy = sample_xy.data();
    if (motion.sampled_3d()) {
      time_lens = time_lens_table(target.width, target.height, target.sampler);
      target.time_lens = time_lens.data();
      time_strata = time_stratum_table(target.width, target.height, target.sampler);
      target.time_stratum_sample = time_strata.data();
    }
    detail::sample_grids(target, camera, motion.keys, motion.sampled_3d(), grids,
                         settings.keep_stage_data, buffers, stats, progress);
  }
  stats.stage_ms["sample"] = ms_since(t0);
  if (settings.keep_stage_data) copy_stage_data(scene, settings, split.leaves, grids, buffers, out);

  t0 = Clock::now();
  ResolvedSamples rs;
  rs.width = target.width;
  rs.height = target.height;
  rs.sampler = target.sampler;
  rs.color = std::move(buffers.color);
  rs.sample_xy = std::move(sample_xy);
  rs.keys = std::move(buffers.keys);
  {
    StageProgress progress(settings.progress, "filter", uint64_t(target.height));
    out.image = filter_samples(rs, options, settings.moments, progress);
  }
  stats.stage_ms["filter"] = ms_since(t0);

  stats.total_ms = ms_since(t_frame);
  stats.peak_rss_bytes = peak_rss_bytes();
  return out;
}

template <typename T>
FrameOutput render_typed(const Scene& scene, const RenderSettings& settings) {
  check_frame_settings(scene, settings);
  const FrameMotion motion = frame_motion(scene);
  switch (motion.slots()) {
    case 1:
      return render_keyed<T, 1>(scene, settings, motion);
    case 2:
      return render_keyed<T, 2>(scene, settings, motion);
    default:
      return render_keyed<T, 4>(scene, settings, motion);
  }
}

}  // namespace

FrameOutput render_cpu(const Scene& scene, const RenderSettings& requested) {
  RenderSettings settings = requested;
  settings.backend = Backend::kCpu;
  const int threads = settings.threads > 0 ? settings.threads : tbb::info::default_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  FrameOutput out = settings.precision == Precision::kDouble ? render_typed<double>(scene, settings)
                                                             : render_typed<float>(scene, settings);
  write_settings_metadata(settings, out.image);
  out.stats.device = "cpu: " + std::to_string(threads) + " threads";
  out.stats.frame_ms = out.stats.total_ms;
  return out;
}

}  // namespace reyes
