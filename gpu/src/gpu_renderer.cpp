// Host side of the GPU renderer: turns a Scene into device-ready plain data, runs the frame
// (frame_driver.cu) and assembles the FrameOutput exactly as the CPU renderer does (image
// channels and metadata, RenderStats, StageData in canonical order with winners remapped).
#include "reyes/gpu/gpu_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "device_interface.h"
#include "reyes/frame/frame_setup.h"

namespace reyes::gpu {

namespace {

using detail::Counter;

// The kernel variants this build has: static frames every --gpu-min-blocks, moving ones 1 (each
// variant is a whole megakernel to compile and keep). The backend refuses the others with the
// reason (check_settings in reyes/backend/render.h); this guards direct callers.
void check_gpu_variant(const FrameMotion& motion, const GpuSettings& gpu) {
  if (motion.sampled_3d() && gpu.megakernel_min_blocks != 1)
    throw std::invalid_argument("no megakernel variant for a moving frame at min blocks " +
                                std::to_string(gpu.megakernel_min_blocks));
}

detail::HostScene host_scene(const Scene& scene, const RenderSettings& settings) {
  check_frame_settings(scene, settings);
  const FrameMotion motion = frame_motion(scene);
  check_gpu_variant(motion, settings.gpu);
  detail::HostScene hs;
  const RenderOptions& o = scene.options;
  detail::FrameParams& p = hs.params;
  p.split = split_params_for<float>(o);
  p.camera = o.camera.as<float>();
  p.target = raster_target_for(scene, settings);
  FilterTable table = filter_table_for(o.filter);
  p.filter_tx = table.tx;
  p.filter_ty = table.ty;
  p.filter_rx = table.rx;
  p.filter_ry = table.ry;
  hs.filter_table = std::move(table.weights);
  p.exposure_gain = o.exposure_gain;
  p.exposure_gamma = o.exposure_gamma;
  p.light_count = int(scene.lights.size());
  p.moments = settings.moments ? 1 : 0;
  p.keep_winners = settings.keep_stage_data ? 1 : 0;
  p.motion = motion.keys;
  p.motion_slots = motion.slots();
  p.moving = motion.sampled_3d() ? 1 : 0;
  p.displaced = 0;  // set below when a primitive is displaced
  hs.patches.reserve(scene.primitives.size() * size_t(p.motion_slots));
  hs.prims.reserve(scene.primitives.size());
  for (size_t k = 0; k < scene.primitives.size(); ++k) {
    const Primitive& prim = scene.primitives[k];
    for (const BezierPatch<double>& key : primitive_keys(scene, motion, k))
      hs.patches.push_back(convert_patch<float>(key));
    detail::PrimInfo info;
    info.u_range[0] = prim.u_range[0], info.u_range[1] = prim.u_range[1];
    info.v_range[0] = prim.v_range[0], info.v_range[1] = prim.v_range[1];
    info.material = prim.material;
    info.flags = grid_flags(prim.sides == 1, prim.flip_normal);
    const Displacement* disp = primitive_displacement(scene, k);
    info.displacement = disp ? prim.displacement : -1;
    info.displacement_bound = disp ? disp->bound : 0.0f;
    info.variables = prim.variables;
    if (disp) p.displaced = 1;
    hs.prims.push_back(info);
  }
  hs.displacements = scene.displacements;
  hs.texels = scene.texels;
  for (const PrimitiveVariables<double>& v : scene.variables)
    hs.variables.push_back(convert_variables<float>(v));
  hs.materials = scene.materials;
  if (hs.materials.empty()) hs.materials.push_back(Material{});
  hs.lights = scene.lights;
  return hs;
}

void fill_stats(const detail::FrameResult& r, size_t prims, RenderStats& s) {
  const uint64_t* c = r.counters;
  s.patches_in = prims;
  s.bound_tests = c[detail::kBoundTests];
  s.splits = c[detail::kSplits];
  s.eye_splits = c[detail::kEyeSplits];
  s.culled_frustum = c[detail::kCulledFrustum];
  s.culled_backface = c[detail::kCulledBackface];
  s.eye_split_dropped = c[detail::kEyeSplitDropped];
  s.forced_dice = c[detail::kForcedDice];
  s.grids = c[detail::kGrids];
  s.vertices = c[detail::kVertices];
  s.micropolygons = c[detail::kMicropolygons];
  s.displaced_outside_bound = c[detail::kDisplacedOutsideBound];
  s.micropolygons_outside_guard_band = c[detail::kOutsideGuardBand];
  s.samples_tested = c[detail::kSamplesTested];
  s.samples_covered = c[detail::kSamplesCovered];
  s.samples_hit = c[detail::kSamplesHit];
  s.max_split_depth = uint32_t(c[detail::kMaxSplitDepth]);
}

void fill_counters(const detail::FrameResult& r, std::map<std::string, uint64_t>& m) {
  const uint64_t* c = r.counters;
  m["split.popped"] = c[detail::kSplitPopped];
  m["split.pushed"] = c[detail::kSplitPushed];
  m["dice.popped"] = c[detail::kDicePopped];
  m["dice.pushed"] = c[detail::kDicePushed];
  m["sample.popped"] = c[detail::kSamplePopped];
  m["sample.pushed"] = c[detail::kSamplePushed];
  m["queue.split.high_water"] = c[detail::kSplitHighWater];
  m["queue.dice.high_water"] = c[detail::kDiceHighWater];
  m["queue.sample.high_water"] = c[detail::kSampleHighWater];
  m["queue.split.capacity"] = r.capacities.split_items;
  m["queue.dice.capacity"] = r.capacities.dice_items;
  m["pool.grids.capacity"] = r.capacities.grids;
  m["pool.vertices.capacity"] = r.capacities.vertices;
  m["leaves.capacity"] = r.capacities.leaves;
  m["megakernel.idle_turns"] = c[detail::kIdleSpins];
  m["megakernel.blocks"] = uint64_t(r.blocks);
  m["megakernel.workers"] = uint64_t(r.workers);
  m["multipass.split_levels"] = c[detail::kSplitLevels];
  m["attempts"] = uint64_t(r.attempts);
  m["bands"] = uint64_t(r.bands);
  m["bands.restarted"] = uint64_t(r.band_restarts);
  m["resolve.collision_entries"] = c[detail::kResolveCollisionEntries];
  m["resolve.ambiguous_samples"] = c[detail::kResolveAmbiguous];
  m["resolve.missed_samples"] = c[detail::kResolveMissed];
}

// StageData in the reference's canonical order: leaves by leaf_less, grids in leaf order,
// winners remapped from pool slots to canonical grid indices.
void fill_stage_data(const Scene& scene, const RenderSettings& settings, detail::FrameResult& r,
                     StageData& sd) {
  sd.info = frame_info_for(scene, settings);
  sd.info.arithmetic = verification_build() ? "strict" : "contracted";

  const size_t nl = r.leaves.size();
  std::vector<uint32_t> order(nl);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return leaf_less(r.leaves[a], r.leaves[b]); });
  std::vector<uint32_t> canon_leaf(nl);
  sd.leaves.resize(nl);
  for (size_t k = 0; k < nl; ++k) {
    canon_leaf[order[k]] = uint32_t(k);
    sd.leaves[k] = r.leaves[order[k]];
  }
  // Sampled grids (backface-culled ones are leaves only, as in the reference).
  std::vector<uint32_t> slots;
  for (uint32_t s = 0; s < r.grids.size(); ++s)
    if (!r.grids[s].culled) slots.push_back(s);
  std::sort(slots.begin(), slots.end(), [&](uint32_t a, uint32_t b) {
    return canon_leaf[r.grids[a].leaf_index] < canon_leaf[r.grids[b].leaf_index];
  });
  std::vector<uint32_t> canon_grid(r.grids.size(), ~0u);
  size_t total_vertices = 0;
  for (uint32_t s : slots) total_vertices += size_t(r.grids[s].nu + 1) * (r.grids[s].nv + 1);
  sd.grids.resize(slots.size());
  sd.P.resize(total_vertices * 3);
  sd.N.resize(total_vertices * 3);
  sd.Ci.resize(total_vertices * 3);
  sd.Oi.assign(total_vertices * 3, 1.0f);
  sd.u.resize(total_vertices);
  sd.v.resize(total_vertices);
  // Later motion keys, key-major like the reference's (r.P_later: key-major, stride nv).
  const size_t nv = r.P.size() / 3;
  const size_t later = nv ? r.P_later.size() / (nv * 3) : 0;
  sd.P_later.resize(later * total_vertices * 3);
  uint32_t offset = 0;
  for (size_t k = 0; k < slots.size(); ++k) {
    const detail::GridRecord& g = r.grids[slots[k]];
    canon_grid[slots[k]] = uint32_t(k);
    GridHeader& h = sd.grids[k];
    h.leaf_index = canon_leaf[g.leaf_index];
    h.prim_id = g.prim_id;
    h.nu = g.nu;
    h.nv = g.nv;
    h.vertex_offset = offset;
    h.flags = g.flags;
    const size_t count = size_t(g.nu + 1) * (g.nv + 1);
    for (size_t i = 0; i < count; ++i) {
      const size_t src = g.vertex_offset + i, dst = offset + i;
      for (int c = 0; c < 3; ++c) {
        sd.P[dst * 3 + c] = double(r.P[src * 3 + c]);
        sd.N[dst * 3 + c] = double(r.N[src * 3 + c]);
        sd.Ci[dst * 3 + c] = r.Ci[src * 3 + c];
      }
      for (size_t k = 0; k < later; ++k)
        for (int c = 0; c < 3; ++c)
          sd.P_later[(k * total_vertices + dst) * 3 + c] =
              double(r.P_later[(k * nv + src) * 3 + c]);
      sd.u[dst] = r.u[src];
      sd.v[dst] = r.v[src];
    }
    offset += uint32_t(count);
  }
  const size_t ns = r.keys.size();
  sd.samples.resize(ns);
  for (size_t i = 0; i < ns; ++i) {
    SampleDumpRecord& rec = sd.samples[i];
    rec.key = r.keys[i];
    if (rec.key == kEmptyKey) {
      rec.grid = ~0u;
      rec.mp = ~0u;
      rec.color[0] = rec.color[1] = rec.color[2] = 0.0f;
    } else {
      const uint32_t slot = r.winner_slot[i];
      rec.grid = slot < canon_grid.size() ? canon_grid[slot] : ~0u;
      rec.mp = r.winner_mp[i];
      for (int c = 0; c < 3; ++c) rec.color[c] = r.color[i * 3 + c];
    }
  }
}

}  // namespace

bool device_available(std::string* reason, int device) {
  std::string name;
  return detail::probe_device(device, reason, &name);
}

std::string device_name(int device) {
  std::string name, reason;
  if (!detail::probe_device(device, &reason, &name)) return "none (" + reason + ")";
  return name;
}

double measure_device_bandwidth_gbs(size_t bytes, int repeats, int device) {
  return detail::measure_copy_bandwidth(bytes, repeats, device);
}

bool verification_build() {
#ifdef REYES_GPU_VERIFICATION_BUILD
  return true;
#else
  return false;
#endif
}

FrameOutput render_gpu(const Scene& scene, const RenderSettings& requested) {
  const auto t0 = std::chrono::steady_clock::now();
  RenderSettings settings = requested;
  settings.backend = Backend::kGpu;
  if (settings.progress) settings.progress("gpu frame", 0);
  detail::HostScene hs = host_scene(scene, settings);
  detail::FrameRequest req;
  req.scene = &hs;
  req.gpu = settings.gpu;
  req.keep_stage_data = settings.keep_stage_data;
  detail::FrameResult r = detail::run_frame(req);

  FrameOutput out;
  const int W = scene.options.camera.xres, H = scene.options.camera.yres;
  out.image = Image(W, H, image_channel_names(settings.moments));
  out.image.data = std::move(r.image);
  fill_stats(r, scene.primitives.size(), out.stats);
  out.stats.samples_total =
      uint64_t(W) * uint64_t(H) * uint64_t(sampler_for(scene, settings).spp());
  for (const auto& kv : r.stage_ms) out.stats.stage_ms["gpu_" + kv.first] = kv.second;
  out.stats.stage_ms["gpu_frame"] = r.frame_ms;
  if (settings.keep_stage_data) fill_stage_data(scene, settings, r, out.stages);
  out.stats.total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.stats.peak_rss_bytes = peak_rss_bytes();
  out.stats.device = device_name(settings.gpu.device);
  out.stats.frame_ms = r.frame_ms;
  fill_counters(r, out.stats.counters);
  write_settings_metadata(settings, out.image);
  if (settings.progress) settings.progress("done", 1.0);
  return out;
}

}  // namespace reyes::gpu
