// Internal interface between the host side (gpu_renderer.cpp: scene conversion, StageData
// assembly) and the CUDA side (frame_driver.cu and the kernels). Plain data only: no CUDA
// types, so both compilers read it.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "reyes/core/motion.h"
#include "reyes/core/rasterize.h"
#include "reyes/core/records.h"
#include "reyes/core/shading.h"
#include "reyes/core/split_decision.h"
#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace reyes::gpu::detail {

// What the device needs to know about one primitive besides its control points.
struct PrimInfo {
  float u_range[2], v_range[2];
  int32_t material;
  uint32_t flags;            // GridFlags: kGridSidesOne, kGridFlipNormal
  int32_t displacement;      // index into the frame's displacements; -1: not displaced
  float displacement_bound;  // camera space (0 when not displaced)
  int32_t variables;         // index into the frame's variables; -1: none
};

// The frame's parameters, identical for every procedure.
struct FrameParams {
  SplitParams<float> split;
  CameraT<float> camera;
  RasterTarget target;
  float exposure_gain, exposure_gamma;
  int filter_rx, filter_ry;  // the filter table's reach (FilterTable, frame_setup.h)
  int filter_tx, filter_ty;  // its half extent in 1/256 px
  int light_count;
  int moments;       // add the moment channels
  int keep_winners;  // record (grid slot, mp) per sample in the resolve pass
  // Motion and lens (frame_motion): the keys over the shutter, the compiled key count K, and
  // whether each sample sees the micropolygons at its own time and lens position.
  MotionKeys motion;
  int motion_slots;
  int moving;
  int displaced;  // some primitive is displaced (others pay nothing for it)
  // The pixel rows this pass filters, [band_row0, band_row0 + band_rows): the whole frame, or
  // a band whose samples (target.row0/rows) reach the filter's support around it.
  int band_row0, band_rows;
};

struct HostScene {
  FrameParams params;
  std::vector<BezierPatch<float>> patches;  // K per primitive (motion_slots), prim-major
  std::vector<PrimInfo> prims;
  std::vector<Material> materials;
  std::vector<PrimitiveVariables<float>> variables;  // Scene::variables
  std::vector<Light> lights;
  std::vector<Displacement> displacements;  // Scene::displacements
  std::vector<float> texels;                // Scene::texels (height maps)
  // The frame layer's filter table (filter_table_for): the CPU filter's weights exactly.
  std::vector<float> filter_table;
};

// A grid as the device stores it (one per diced leaf, in pool-slot order).
struct GridRecord {
  uint32_t leaf_index;  // into the device leaf array (arrival order)
  uint32_t prim_id;
  uint16_t nu, nv;
  uint32_t vertex_offset;
  uint32_t flags;  // GridFlags
  uint32_t leaf_hash;
  uint32_t culled;  // 1: Sides 1 and every micropolygon faces away (not sampled)
};

// Per-frame device counters (also the stats of the frame). Indices into a uint64 array.
enum Counter : int {
  kBoundTests = 0,
  kSplits,
  kEyeSplits,
  kCulledFrustum,
  kCulledBackface,
  kEyeSplitDropped,
  kForcedDice,
  kGrids,          // sampled grids (backface-culled ones excluded)
  kVertices,       // of sampled grids
  kMicropolygons,  // of sampled grids
  kOutsideGuardBand,
  kSamplesTested,
  kSamplesHit,  // tests that covered (sample-test efficiency = hit / tested)
  kSamplesCovered,
  kMaxSplitDepth,
  kLeaves,       // leaf records appended
  kGridSlots,    // grid pool slots used (culled ones included)
  kVertexSlots,  // grid pool vertices used
  kSplitPushed,  // split queue: items pushed (roots included)
  kDicePushed,
  kSamplePushed,
  kSplitHighWater,  // most items waiting in the queue at once
  kDiceHighWater,
  kSampleHighWater,
  kSplitPopped,  // items taken by Bound+Split workers
  kDicePopped,
  kSamplePopped,
  kIdleSpins,  // megakernel: loop turns that found no work
  kOverflow,   // bit 0 split queue, 1 dice queue, 2 sample queue, 3 grid pool, 4 vertices, 5 leaves
  kSplitLevels,              // multipass: launches of the split level kernel
  kResolveCollisionEntries,  // resolve: (id, payload) pairs listed for ids seen more than once
  kResolveAmbiguous,         // resolve: covered samples whose winner id was ambiguous
  kResolveMissed,            // resolve: covered samples no candidate matched (0 unless a bug)
  kDisplacedOutsideBound,    // grid vertices displaced farther than their displacementbound
  kCounterCount
};

struct Capacities {
  uint32_t split_items = 1u << 15;
  uint32_t dice_items = 1u << 15;
  uint32_t grids = 1u << 15;  // grid pool slots (the sample queue holds slot numbers)
  uint32_t vertices = 1u << 22;
  uint32_t leaves = 1u << 16;
  uint32_t collisions = 1u << 12;  // resolve: (id, payload) pairs of micropolygon ids seen twice
};

struct FrameRequest {
  const HostScene* scene = nullptr;
  GpuSettings gpu;  // schedule, device, kernel variants, initial capacities
  bool keep_stage_data = false;
};

struct FrameResult {
  std::vector<float> image;  // width * height * channels (R G B A Z [+7 moments])
  int channels = 5;
  uint64_t counters[kCounterCount] = {};
  double frame_ms = 0;
  std::map<std::string, double> stage_ms;
  int attempts = 1;       // 1 + reruns after an overflow (summed over bands)
  int bands = 1;          // row bands the frame was sampled in (GpuSettings::band_rows)
  int band_restarts = 0;  // bands started again, shorter, when the pools outgrew the budget
  Capacities capacities;  // those of the successful attempt
  int workers = 0;        // megakernel: resident blocks * warps per block
  int blocks = 0;
  // Copied back when keep_stage_data.
  std::vector<LeafRecord> leaves;
  std::vector<GridRecord> grids;
  std::vector<float> P, N, u, v, Ci;  // 3 per vertex for P, N, Ci
  std::vector<float> P_later;         // keys 1..K-1, key-major, 3 per vertex
  std::vector<uint64_t> keys;
  std::vector<float> color;  // 3 per sample
  std::vector<uint32_t> winner_slot, winner_mp;
};

// Renders one frame on the device (frame_driver.cu). Throws std::runtime_error on CUDA errors.
FrameResult run_frame(const FrameRequest& request);

// Whether `device` can run this build's kernels; its name and multiprocessor count.
bool probe_device(int device, std::string* reason, std::string* name);

// Device-to-device copy bandwidth in GB/s (bytes read + bytes written), `bytes` per copy.
double measure_copy_bandwidth(size_t bytes, int repeats, int device);

}  // namespace reyes::gpu::detail
