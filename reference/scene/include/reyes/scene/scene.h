// A parsed scene: options, camera-space lights and bicubic Bezier primitives, ready for either
// renderer. Everything the pipeline reads is plain data; the RIB parser produces it.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "reyes/core/bezier.h"
#include "reyes/core/camera.h"
#include "reyes/core/displacement.h"
#include "reyes/core/pixel_filter.h"
#include "reyes/core/primitive_variables.h"
#include "reyes/core/shading.h"

namespace reyes {

struct RenderOptions {
  Camera camera;  // derived: call update_camera() after changing any field below it
  // What the RIB said, from which `camera` is derived.
  int xres = 640, yres = 480;
  float pixel_aspect = 1;
  float frame_aspect = 0;  // FrameAspectRatio; 0 = from the resolution
  bool screen_window_set = false;
  double screen_window[4] = {-1, 1, -1, 1};           // left right bottom top
  Projection projection = Projection::kOrthographic;  // the RenderMan default
  float fov = 90;                                     // degrees, Projection "perspective" "fov"
  double near_clip = 1e-3, far_clip = 1e30;           // Clipping (see README for the default)
  int pixel_samples_x = 2, pixel_samples_y = 2;       // PixelSamples (RenderMan default 2 2)
  float shading_rate = 1;                             // ShadingRate: micropolygon area in pixels
  PixelFilter filter;
  float exposure_gain = 1, exposure_gamma = 1;
  bool jitter = true;                          // Hider "hidden" "jitter"
  double shutter_open = 0, shutter_close = 0;  // Shutter (RenderMan's default 0 0: no blur)
  // DepthOfField fstop focallength focaldistance; fstop 0 (or infinite): a pinhole.
  double fstop = 0, focal_length = 0, focal_distance = 1;
  int grid_size = 256;  // Option "limits" "gridsize": micropolygons per grid
  int eye_splits = 10;  // Option "limits" "eyesplits"
  // Option "dice" "watertight" [1|0] or --dicing: neighbouring grids agree on shared edges
  // (reyes/core/crack_free.h); 0 dices each leaf at its own rate (cracks can open).
  bool crack_free_dicing = true;
  // --displacement on|off (a sweep axis): off renders every primitive as if it had no
  // Displacement (no displacement, no displacementbound), to measure what displacement costs.
  bool displacement = true;
  // Option "limits" "bucketsize": the CPU samples frames bucket row by bucket row, rows of
  // bucket_size[1] pixels across the whole width (reference/cpu/src/bucket_rows.cpp); 0 when the
  // scene does not say (bucket_row_height, frame_setup.h, picks the rows then).
  int bucket_size[2] = {0, 0};
  std::string display_name;  // Display: the default output file
  std::string display_type, display_mode;
};

// One bicubic Bezier patch in camera space, with what shading it needs.
struct Primitive {
  BezierPatch<double> patch;  // camera space, rows along u
  // Parameter range this patch covers in the patch it came from (PatchMesh pieces keep the
  // range of their mesh cell so `showuv` and texture-like shading are continuous).
  float u_range[2] = {0, 1}, v_range[2] = {0, 1};
  int32_t material = 0;       // index into Scene::materials
  int32_t sides = 2;          // Sides 1 or 2
  bool flip_normal = false;   // Orientation/handedness: true when N = -(dPdu x dPdv) faces out
  uint32_t source_line = 0;   // RIB line of the Patch/PatchMesh request, for messages
  int32_t displacement = -1;  // index into Scene::displacements; -1: not displaced
  int32_t variables = -1;     // index into Scene::variables; -1: none (the material's Cs, N, uv)
  // Motion (MotionBegin around its transforms, the camera's or its P): the patch in camera
  // space at each of these times, ascending; `patch` is the first. Empty when it does not move.
  std::vector<double> motion_times;
  std::vector<BezierPatch<double>> motion_patches;
};

// Derives the camera (screen window, field of view, clipping) from the RIB options, following
// the RenderMan rules: the default screen window spans [-1,1] on the shorter axis of the frame.
inline void update_camera(RenderOptions& o) {
  Camera& c = o.camera;
  c.xres = o.xres;
  c.yres = o.yres;
  c.projection = o.projection;
  double aspect = o.frame_aspect > 0 ? o.frame_aspect : double(o.xres) * o.pixel_aspect / o.yres;
  if (o.screen_window_set) {
    c.screen_left = o.screen_window[0];
    c.screen_right = o.screen_window[1];
    c.screen_bottom = o.screen_window[2];
    c.screen_top = o.screen_window[3];
  } else if (aspect >= 1) {
    c.screen_left = -aspect, c.screen_right = aspect, c.screen_bottom = -1, c.screen_top = 1;
  } else {
    c.screen_left = -1, c.screen_right = 1, c.screen_bottom = -1 / aspect,
    c.screen_top = 1 / aspect;
  }
  const double kPi = 3.14159265358979323846;
  c.inv_tan_half_fov = 1.0 / std::tan(double(o.fov) * kPi / 360.0);
  c.near_clip = o.near_clip;
  c.far_clip = o.far_clip;
  // Thin lens: radius = focal length / (2 f-stop); a pinhole without DepthOfField.
  const bool lens = o.projection == Projection::kPerspective && o.fstop > 0 &&
                    std::isfinite(o.fstop) && o.focal_length > 0;
  c.lens_radius = lens ? o.focal_length / (2.0 * o.fstop) : 0.0;
  c.focal_distance = o.focal_distance;
}

// A height map read from a one-channel (or luminance of an RGB) OpenEXR file; its texels
// live in Scene::texels from `offset`.
struct HeightMap {
  std::string path;
  int width = 0, height = 0;
  uint32_t offset = 0;
};

// What the scene's SubdivisionMeshes became (the RIB reader's conversion to patches).
struct SubdivisionSummary {
  uint64_t meshes = 0, patches = 0;
  uint64_t exact = 0, fitted = 0;  // regular B-spline patches / fitted near irregularities
  int max_level = 0;               // the deepest uniform refinement
  double worst_fit_relative = 0;   // largest fit error, relative to its mesh's size
};

struct Scene {
  RenderOptions options;
  std::vector<Material> materials;  // materials[0] always exists (the default surface)
  // One per displaced primitive (Displacement holds the primitive's scale, bound and (s, t)
  // range); the texels of every height map, concatenated, and where each map is.
  std::vector<Displacement> displacements;
  std::vector<float> texels;
  std::vector<HeightMap> height_maps;
  std::vector<Light> lights;  // camera space
  std::vector<Primitive> primitives;
  // The primitive variables (Cs, N, st) of the primitives that have them, over each one's own
  // [0,1]^2 (reyes/core/primitive_variables.h); N in camera space at shutter open.
  std::vector<PrimitiveVariables<double>> variables;
  std::string source_path;            // the RIB file it was read from
  std::vector<std::string> warnings;  // one line per warning (already printed when parsed)
  // Every occurrence of a warning, by kind: the request it is about ("Sphere", "Shutter",
  // "Surface", ...), also the repeats of a warning printed once.
  std::map<std::string, uint64_t> warning_counts;
  // What the scene asked for and is not rendered, by request: primitives ("Sphere", "Patch"
  // outside the world) and lights ("LightSource" of an unknown shader). Verify warns on any.
  std::map<std::string, uint64_t> skipped;
  SubdivisionSummary subdivision;
};

// Primitive i's displacement, or null when it is not displaced (or displacement is off).
inline const Displacement* primitive_displacement(const Scene& scene, size_t i) {
  const int32_t d = scene.primitives[i].displacement;
  return scene.options.displacement && d >= 0 ? &scene.displacements[size_t(d)] : nullptr;
}

}  // namespace reyes
