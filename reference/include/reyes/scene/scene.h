// A parsed scene: options, camera-space lights and bicubic Bezier primitives, ready for either
// renderer. Everything the pipeline reads is plain data; the RIB parser produces it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "reyes/core/bezier.h"
#include "reyes/core/camera.h"
#include "reyes/core/shading.h"

namespace reyes {

enum class FilterType : int32_t { kBox = 0, kTriangle = 1, kGaussian = 2, kCatmullRom = 3 };

struct PixelFilter {
  FilterType type = FilterType::kGaussian;  // the RenderMan default: gaussian 2 2
  float xwidth = 2, ywidth = 2;
};

struct RenderOptions {
  Camera camera;  // resolution, projection, screen window and clipping
  int pixel_samples_x = 2, pixel_samples_y = 2;  // PixelSamples (RenderMan default 2 2)
  float shading_rate = 1;                         // ShadingRate: micropolygon area in pixels
  PixelFilter filter;
  float exposure_gain = 1, exposure_gamma = 1;
  bool jitter = true;              // Hider "hidden" "jitter"
  int grid_size = 256;             // Option "limits" "gridsize": micropolygons per grid
  int eye_splits = 10;             // Option "limits" "eyesplits"
  int bucket_size[2] = {16, 16};   // Option "limits" "bucketsize" (accepted; whole-frame sampler)
  std::string display_name;        // Display: the default output file
  std::string display_type, display_mode;
};

// One bicubic Bezier patch in camera space, with what shading it needs.
struct Primitive {
  BezierPatch<double> patch;  // camera space, rows along u
  // Parameter range this patch covers in the patch it came from (PatchMesh pieces keep the
  // range of their mesh cell so `showuv` and texture-like shading are continuous).
  float u_range[2] = {0, 1}, v_range[2] = {0, 1};
  int32_t material = 0;     // index into Scene::materials
  int32_t sides = 2;        // Sides 1 or 2
  bool flip_normal = false; // Orientation/handedness: true when N = -(dPdu x dPdv) faces out
  uint32_t source_line = 0; // RIB line of the Patch/PatchMesh request, for messages
};

struct Scene {
  RenderOptions options;
  std::vector<Material> materials;  // materials[0] always exists (the default surface)
  std::vector<Light> lights;        // camera space
  std::vector<Primitive> primitives;
  std::string source_path;          // the RIB file it was read from
  std::vector<std::string> warnings;  // one line per warning (already printed when parsed)
};

}  // namespace reyes
