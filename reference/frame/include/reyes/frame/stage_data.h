// What each stage produced in one frame, in canonical order: the content of a dump, and what
// the verification framework compares. Either renderer fills it (the GPU after copying back).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "reyes/core/camera.h"
#include "reyes/core/grid.h"
#include "reyes/core/motion.h"
#include "reyes/core/rasterize.h"
#include "reyes/core/records.h"

namespace reyes {

struct GridHeader {
  uint32_t leaf_index;  // into StageData::leaves
  uint32_t prim_id;
  uint16_t nu, nv;         // micropolygons; (nu+1)*(nv+1) vertices, row-major along u
  uint32_t vertex_offset;  // first vertex in the vertex arrays
  uint32_t flags;          // bit 0: Sides 1 (backfaces culled); bit 1: normal flipped
};

// One sample of the final sample buffer.
struct SampleDumpRecord {
  uint64_t key;   // visibility key (kEmptyKey when uncovered)
  uint32_t grid;  // canonical grid index of the winner (~0u when uncovered)
  uint32_t mp;    // micropolygon index in that grid, j * nu + i
  float color[3];
  uint32_t reserved = 0;  // explicit padding, so records (and dump files) are deterministic
};

// Everything needed to interpret the records: how samples were placed, how P projects.
struct FrameInfo {
  std::string backend = "cpu";      // "cpu" or "gpu"
  std::string precision = "float";  // scalar type of P and N: "float" or "double"
  // How the renderer's build rounds: "strict" (every operation rounded on its own, as the
  // verification build and x86-64 without FMA do) or "contracted" (a * b + c fused, as nvcc's
  // default and -ffp-contract=fast with FMA do); "unknown" in dumps that predate the field.
  std::string arithmetic = "unknown";
  std::string scene;
  int width = 0, height = 0;
  SamplerParams sampler;
  Rasterizer rasterizer = Rasterizer::kBoundingBox;
  CameraT<double> camera;  // with the thin lens (lens_radius 0: a pinhole)
  // Motion keys over the shutter (normalized times; count 1: nothing moves) and the shutter.
  MotionKeys motion;
  double shutter_open = 0, shutter_close = 0;
  int motion_slots() const { return motion_key_slots(motion.count); }
  float shading_rate = 1;
  int grid_size = 256, eye_split_limit = 10;
  bool crack_free_dicing = true;  // Option "dice" "watertight" / --dicing
  bool displacement = true;       // --displacement: Displacement shaders applied
};

struct StageData {
  FrameInfo info;
  std::vector<LeafRecord> leaves;  // sorted with leaf_less
  std::vector<GridHeader> grids;   // one per diced leaf, in leaf order
  // Per vertex, indexed by GridHeader::vertex_offset. Values are exactly the renderer's
  // (float values widen to double exactly).
  std::vector<double> P, N;  // camera space, 3 per vertex (P: the first key)
  // P at motion keys 1 .. info.motion_slots() - 1, key-major: ((k - 1) * vertices + v) * 3 + c.
  std::vector<double> P_later;
  std::vector<float> u, v;                // primitive parameters
  std::vector<float> Ci, Oi;              // shaded colour and opacity, 3 per vertex
  std::vector<SampleDumpRecord> samples;  // width * height * spp, pixel-major
};

}  // namespace reyes
