// The physical check: Embree on the scene's original Bezier patches, finely tessellated in
// camera space (exact for a plane, converging for a curved surface), one ray per sample from
// the eye, against the dump's sample buffer. It measures the geometric error of the Reyes
// approximation (dicing, fixed-point snapping), and finds holes: samples the true surface
// covers well inside its coverage (every probe `band` pixels around hits it at a nearby depth)
// that the render leaves empty or fills with something farther away (a crack).
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <type_traits>

#include "oracle_internal.h"
#include "reyes/compare/oracle.h"
#include "reyes/core/bezier.h"
#include "reyes/core/camera.h"
#include "reyes/core/displacement.h"
#include "reyes/core/records.h"
#include "reyes/core/sampler.h"

namespace reyes {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Rays from the eye of the dump's camera (the render's projection), clipped as the render is.
struct EyeRays {
  const Camera& cam;
  float near_clip, far_clip;
  bool perspective;

  explicit EyeRays(const Camera& c)
      : cam(c),
        near_clip(float(c.near_clip)),
        far_clip(float(std::fmin(c.far_clip, 3.0e38))),
        perspective(c.projection == Projection::kPerspective) {}

  // Lane k: the ray through raster point (rx, ry), direction scaled so that the ray parameter
  // is camera depth (perspective), or along +z from the screen (orthographic).
  void set(RTCRayHit16& rh, int k, double rx, double ry) const {
    const double sx = cam.screen_left + rx * (cam.screen_right - cam.screen_left) / cam.xres;
    const double sy = cam.screen_top - ry * (cam.screen_top - cam.screen_bottom) / cam.yres;
    if (perspective)
      oracle_detail::set_ray_lane(rh, k, 0.0f, 0.0f, float(sx / cam.inv_tan_half_fov),
                                  float(sy / cam.inv_tan_half_fov), near_clip, far_clip, 0.0f);
    else
      oracle_detail::set_ray_lane(rh, k, float(sx), float(sy), 0.0f, 0.0f, near_clip, far_clip,
                                  0.0f);
  }
};

// The scene's patches as one triangle soup in camera space.
struct SurfaceMesh {
  std::vector<float> verts;  // xyz per vertex
  std::vector<uint32_t> index;
  std::vector<uint32_t> tri_prim;  // the primitive of each triangle
  uint64_t skipped = 0;            // degenerate, or Sides 1 and facing away
  size_t triangles() const { return index.size() / 3; }
};

// The (n+1) x (n+1) lattice of surface points, row by row. The true surface is the displaced
// one (the shaders' shared definition, along the patch's analytic normal) when the render
// displaced it.
std::vector<Vec3<double>> patch_lattice(const Scene& scene, const Primitive& prim, bool displaced,
                                        int n) {
  const int row = n + 1;
  std::vector<Vec3<double>> P(size_t(row) * size_t(row));
  DisplacementRef disp;
  if (displaced && prim.displacement >= 0)
    disp.shader = &scene.displacements[size_t(prim.displacement)];
  disp.texels = scene.texels.data();
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double s = double(i) / n, t = double(j) / n;
      Vec3<double> p = patch_position(prim.patch, s, t);
      if (disp.active()) {
        double moved;
        p = displaced_patch_point(disp, prim.patch, p, s, t, float(s), float(t), prim.flip_normal,
                                  moved);
      }
      P[size_t(j) * size_t(row) + size_t(i)] = p;
    }
  return P;
}

// False for a degenerate triangle, and for a Sides-1 one facing away from the eye: with the
// rasterizer's convention (positive raster area, y down) the normal (b - a) x (c - a) of a
// facing triangle points towards the eye.
bool keep_triangle(const Vec3<double>& a, const Vec3<double>& b, const Vec3<double>& c,
                   bool sides_one, bool perspective) {
  const Vec3<double> normal = cross(b - a, c - a);
  if (dot(normal, normal) == 0) return false;
  if (!sides_one) return true;
  const Vec3<double> view = perspective ? a : Vec3<double>(0, 0, 1);
  return !(dot(normal, view) > 0);
}

// Two triangles per lattice quad, wound as the rasterizer winds the patch's micropolygons.
void append_patch_triangles(const std::vector<Vec3<double>>& P, int n, const Primitive& prim,
                            uint32_t prim_index, uint32_t base, bool perspective,
                            SurfaceMesh& mesh) {
  const int row = n + 1;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int c[4] = {j * row + i, j * row + i + 1, (j + 1) * row + i + 1, (j + 1) * row + i};
      for (int tri = 0; tri < 2; ++tri) {
        int idx[3] = {c[0], tri == 0 ? c[1] : c[2], tri == 0 ? c[2] : c[3]};
        if (prim.flip_normal) std::swap(idx[1], idx[2]);
        if (!keep_triangle(P[size_t(idx[0])], P[size_t(idx[1])], P[size_t(idx[2])], prim.sides == 1,
                           perspective)) {
          ++mesh.skipped;
          continue;
        }
        for (int k = 0; k < 3; ++k) mesh.index.push_back(base + uint32_t(idx[k]));
        mesh.tri_prim.push_back(prim_index);
      }
    }
}

SurfaceMesh tessellate_scene(const Scene& scene, bool displaced, int n, bool perspective) {
  SurfaceMesh mesh;
  for (const Primitive& prim : scene.primitives) {
    const uint32_t base = uint32_t(mesh.verts.size() / 3);
    const std::vector<Vec3<double>> P = patch_lattice(scene, prim, displaced, n);
    for (const Vec3<double>& p : P) {
      mesh.verts.push_back(float(p.x));
      mesh.verts.push_back(float(p.y));
      mesh.verts.push_back(float(p.z));
    }
    append_patch_triangles(P, n, prim, uint32_t(&prim - scene.primitives.data()), base, perspective,
                           mesh);
  }
  return mesh;
}

DeviceHandle new_embree_device() {
  DeviceHandle device(rtcNewDevice(nullptr));
  if (!device) throw std::runtime_error("physical check: cannot create an Embree device");
  return device;
}

// Robust traversal: a ray through an edge two triangles share must hit one of them, or the
// check would report a hole the render does not have.
SceneHandle build_embree_scene(RTCDevice device, const SurfaceMesh& mesh) {
  SceneHandle scene(rtcNewScene(device));
  rtcSetSceneFlags(scene.get(), RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene.get(), RTC_BUILD_QUALITY_HIGH);
  if (mesh.triangles()) {
    // The scene takes its own reference to the geometry; this one goes at the end of the block.
    const GeometryHandle g(rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE));
    float* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g.get(), RTC_BUFFER_TYPE_VERTEX, 0,
                                                            RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                            mesh.verts.size() / 3));
    std::copy(mesh.verts.begin(), mesh.verts.end(), vb);
    uint32_t* ib = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(g.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(uint32_t), mesh.triangles()));
    std::copy(mesh.index.begin(), mesh.index.end(), ib);
    rtcCommitGeometry(g.get());
    rtcAttachGeometry(scene.get(), g.get());
  }
  rtcCommitScene(scene.get());
  return scene;
}

// A sample the true surface covers and the render leaves empty or fills from farther away:
// a hole unless the band around it shows a silhouette or boundary.
struct Candidate {
  int px, py, s;
  double depth;
  bool covered;      // by something farther (a crack shows what is behind)
  uint32_t prim;     // the true surface's primitive there
  float nx, ny, nz;  // its geometric normal there
  float dx, dy;      // the ray's direction (z = 1)
};

// One thread's share of the coverage pass, merged after it.
struct CoverageTally {
  uint64_t rc = 0, pc = 0, ro = 0, po = 0, both = 0;
  double sum = 0, sum2 = 0, max = 0;
  std::vector<Candidate> candidates;
};

// The sample-buffer layout of the dump: a row of pixels is W * spp consecutive samples.
struct SampleRows {
  const StageData& d;
  int spp;
  size_t row_samples;
  explicit SampleRows(const StageData& data)
      : d(data),
        spp(data.info.sampler.spp()),
        row_samples(size_t(data.info.width) * size_t(data.info.sampler.spp())) {}
  int px(size_t local) const { return int(local / size_t(spp)); }
  int s(size_t local) const { return int(local % size_t(spp)); }
};

// Tallies lane k: the render's sample `s` against the true surface's hit.
void tally_sample(const RTCRayHit16& rh, int k, const SampleDumpRecord& s, int px, int py, int si,
                  const std::vector<uint32_t>& tri_prim, double hole_depth_tolerance,
                  CoverageTally& L) {
  const bool rhit = s.key != kEmptyKey;
  const bool phit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
  L.rc += rhit;
  L.pc += phit;
  L.ro += rhit && !phit;
  L.po += phit && !rhit;
  if (phit && (!rhit || key_depth(s.key) > double(rh.ray.tfar[k]) * (1 + hole_depth_tolerance))) {
    L.candidates.push_back({px, py, si, double(rh.ray.tfar[k]), rhit, tri_prim[rh.hit.primID[k]],
                            rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k], rh.ray.dir_x[k],
                            rh.ray.dir_y[k]});
  }
  if (rhit && phit) {
    ++L.both;
    const double zr = key_depth(s.key), zp = rh.ray.tfar[k];
    const double rel = std::fabs(zr - zp) / std::max(std::fabs(zp), 1e-30);
    L.sum += rel;
    L.sum2 += rel * rel;
    L.max = std::max(L.max, rel);
  }
}

// Row py, 16 samples at a time; a short last packet masks its spare lanes off (they still get
// a valid ray, the first sample's).
void trace_row(RTCScene scene, const EyeRays& eye, const SampleRows& rows, int py,
               const std::vector<uint32_t>& tri_prim, double hole_depth_tolerance,
               CoverageTally& L) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (size_t c0 = 0; c0 < rows.row_samples; c0 += 16) {
    const int m = int(std::min<size_t>(16, rows.row_samples - c0));
    for (int k = 0; k < 16; ++k) {
      valid[k] = k < m ? -1 : 0;
      const size_t local = c0 + size_t(k < m ? k : 0);
      const SampleRecord sr = make_sample(rows.d.info.sampler, rows.px(local), py, rows.s(local));
      eye.set(rh, k, double(sr.x) / kSubpixel, double(sr.y) / kSubpixel);
    }
    rtcIntersect16(valid, scene, &ctx, &rh);
    for (int k = 0; k < m; ++k) {
      const size_t local = c0 + size_t(k);
      tally_sample(rh, k, rows.d.samples[size_t(py) * rows.row_samples + local], rows.px(local), py,
                   rows.s(local), tri_prim, hole_depth_tolerance, L);
    }
  }
}

void merge_coverage(const tbb::enumerable_thread_specific<CoverageTally>& tallies,
                    PhysicalResult& res) {
  double sum = 0, sum2 = 0;
  for (const CoverageTally& L : tallies) {
    res.raster_covered += L.rc;
    res.physical_covered += L.pc;
    res.raster_only += L.ro;
    res.physical_only += L.po;
    res.both += L.both;
    sum += L.sum;
    sum2 += L.sum2;
    res.depth_rel_max = std::max(res.depth_rel_max, L.max);
  }
  if (res.both) {
    res.depth_rel_mean = sum / double(res.both);
    res.depth_rel_rms = std::sqrt(sum2 / double(res.both));
  }
}

// In pixel order, so the reported hole samples do not depend on the thread schedule.
std::vector<Candidate> sorted_candidates(
    const tbb::enumerable_thread_specific<CoverageTally>& tallies) {
  std::vector<Candidate> candidates;
  for (const CoverageTally& L : tallies)
    candidates.insert(candidates.end(), L.candidates.begin(), L.candidates.end());
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.py != b.py ? a.py < b.py : a.px != b.px ? a.px < b.px : a.s < b.s;
  });
  return candidates;
}

// Each probe must hit where the tangent plane at the centre predicts (to second order on a
// smooth surface; a silhouette, a fold or a boundary within the band breaks it).
bool probes_follow_tangent_plane(const RTCRayHit16& rh, const Candidate& c, bool perspective,
                                 double continuity) {
  const Vec3<double> ng(c.nx, c.ny, c.nz);
  const Vec3<double> hit =
      (perspective ? Vec3<double>(c.dx, c.dy, 1) * c.depth : Vec3<double>(0, 0, c.depth));
  for (int k = 0; k < 16; ++k) {
    if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) return false;
    const Vec3<double> org(rh.ray.org_x[k], rh.ray.org_y[k], rh.ray.org_z[k]);
    const Vec3<double> dir(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]);
    const double denom = dot(ng, dir);
    if (!(std::fabs(denom) > 1e-6 * length(ng) * length(dir))) return false;
    const double t_plane = dot(ng, hit - org) / denom;
    if (!(std::fabs(double(rh.ray.tfar[k]) - t_plane) <= continuity * c.depth)) return false;
  }
  return true;
}

// A candidate is a hole if every probe around it (8 at `band` pixels, 8 at half that) hits the
// true surface at a nearby depth: no silhouette or boundary of it within the band.
bool is_interior(RTCScene scene, const EyeRays& eye, const SamplerParams& sampler,
                 const Candidate& c, const PhysicalOptions& opt) {
  const SampleRecord sr = make_sample(sampler, c.px, c.py, c.s);
  const double band = opt.hole_band_pixels;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (int k = 0; k < 16; ++k) {
    const double angle = 2 * 3.14159265358979323846 * (k % 8) / 8;
    const double radius = k < 8 ? band : band * 0.5;
    valid[k] = -1;
    eye.set(rh, k, double(sr.x) / kSubpixel + radius * std::cos(angle),
            double(sr.y) / kSubpixel + radius * std::sin(angle));
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcIntersect16(valid, scene, &ctx, &rh);
  return probes_follow_tangent_plane(rh, c, eye.perspective, opt.hole_continuity);
}

void count_holes(const std::vector<Candidate>& candidates, RTCScene scene, const EyeRays& eye,
                 const SamplerParams& sampler, const PhysicalOptions& opt, PhysicalResult& res) {
  res.hole_candidates = candidates.size();
  for (const Candidate& c : candidates) {
    if (!is_interior(scene, eye, sampler, c, opt)) continue;
    ++res.holes;
    (c.covered ? res.holes_covered_behind : res.holes_uncovered) += 1;
    if (res.hole_samples.size() < 64) res.hole_samples.push_back({c.px, c.py, c.s, c.prim});
  }
}

}  // namespace

PhysicalResult run_physical_check(const Scene& scene, const StageData& d,
                                  const PhysicalOptions& opt) {
  PhysicalResult res;
  res.tessellation = std::max(1, opt.tessellation);
  res.samples = d.samples.size();
  const EyeRays eye(d.info.camera);  // the dump's camera: same projection as the render

  const auto t_build = Clock::now();
  const SurfaceMesh mesh =
      tessellate_scene(scene, d.info.displacement, res.tessellation, eye.perspective);
  res.triangles = mesh.triangles();
  res.skipped_triangles = mesh.skipped;
  // Declared in this order, the scene is released before the device it lives on.
  const DeviceHandle device = new_embree_device();
  const SceneHandle es = build_embree_scene(device.get(), mesh);
  res.build_ms = ms_since(t_build);

  const SampleRows rows(d);
  tbb::enumerable_thread_specific<CoverageTally> tallies;
  const auto t_trace = Clock::now();
  tbb::parallel_for(
      tbb::blocked_range<int>(0, d.info.height), [&](const tbb::blocked_range<int>& range) {
        CoverageTally& L = tallies.local();
        for (int py = range.begin(); py != range.end(); ++py)
          trace_row(es.get(), eye, rows, py, mesh.tri_prim, opt.hole_depth_tolerance, L);
      });
  res.trace_ms = ms_since(t_trace);
  merge_coverage(tallies, res);
  count_holes(sorted_candidates(tallies), es.get(), eye, d.info.sampler, opt, res);
  return res;
}

}  // namespace reyes
