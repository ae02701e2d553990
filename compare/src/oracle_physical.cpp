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
#include <stdexcept>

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
// Lane k: the ray from the eye through raster point (rx, ry), direction scaled so that the
// ray parameter is camera depth (perspective), or along +z from the screen (orthographic).
void set_eye_ray(RTCRayHit16& rh, int k, const Camera& cam, double rx, double ry, float near_clip,
                 float far_clip) {
  const double sx = cam.screen_left + rx * (cam.screen_right - cam.screen_left) / cam.xres;
  const double sy = cam.screen_top - ry * (cam.screen_top - cam.screen_bottom) / cam.yres;
  if (cam.projection == Projection::kPerspective)
    oracle_detail::set_ray_lane(rh, k, 0.0f, 0.0f, float(sx / cam.inv_tan_half_fov),
                                float(sy / cam.inv_tan_half_fov), near_clip, far_clip, 0.0f);
  else
    oracle_detail::set_ray_lane(rh, k, float(sx), float(sy), 0.0f, 0.0f, near_clip, far_clip, 0.0f);
}

}  // namespace

PhysicalResult run_physical_check(const Scene& scene, const StageData& d,
                                  const PhysicalOptions& opt) {
  PhysicalResult res;
  const int n = std::max(1, opt.tessellation);
  res.tessellation = n;
  res.samples = d.samples.size();
  const Camera& cam = d.info.camera;  // the dump's camera: same projection as the render
  const float near_clip = float(cam.near_clip);
  const float far_clip = float(std::fmin(cam.far_clip, 3.0e38));
  const bool perspective = cam.projection == Projection::kPerspective;

  const auto t_build = Clock::now();
  std::vector<float> verts;
  std::vector<uint32_t> index;
  std::vector<uint32_t> tri_prim;  // the primitive of each triangle
  const int row = n + 1;
  for (const Primitive& prim : scene.primitives) {
    const uint32_t base = uint32_t(verts.size() / 3);
    std::vector<Vec3<double>> P(size_t(row) * size_t(row));
    // The true surface is the displaced one (the shaders' shared definition, along the
    // patch's analytic normal) when the render displaced it.
    DisplacementRef disp;
    if (d.info.displacement && prim.displacement >= 0)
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
        verts.push_back(float(p.x));
        verts.push_back(float(p.y));
        verts.push_back(float(p.z));
      }
    const bool sides_one = prim.sides == 1, flip = prim.flip_normal;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int c[4] = {j * row + i, j * row + i + 1, (j + 1) * row + i + 1, (j + 1) * row + i};
        for (int tri = 0; tri < 2; ++tri) {
          int idx[3] = {c[0], tri == 0 ? c[1] : c[2], tri == 0 ? c[2] : c[3]};
          if (flip) std::swap(idx[1], idx[2]);
          const Vec3<double>&a = P[size_t(idx[0])], &b = P[size_t(idx[1])], &cc = P[size_t(idx[2])];
          const Vec3<double> normal = cross(b - a, cc - a);
          if (dot(normal, normal) == 0) {
            ++res.skipped_triangles;
            continue;
          }
          if (sides_one) {
            // Facing, with the rasterizer's convention (positive raster area, y down): the
            // normal (b - a) x (c - a) points towards the eye.
            const Vec3<double> view = perspective ? a : Vec3<double>(0, 0, 1);
            if (dot(normal, view) > 0) {
              ++res.skipped_triangles;
              continue;
            }
          }
          for (int k = 0; k < 3; ++k) index.push_back(base + uint32_t(idx[k]));
          tri_prim.push_back(uint32_t(&prim - scene.primitives.data()));
        }
      }
  }
  res.triangles = index.size() / 3;

  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw std::runtime_error("physical check: cannot create an Embree device");
  RTCScene es = rtcNewScene(device);
  rtcSetSceneFlags(es, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(es, RTC_BUILD_QUALITY_HIGH);
  if (res.triangles) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), verts.size() / 3));
    std::copy(verts.begin(), verts.end(), vb);
    uint32_t* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), res.triangles));
    std::copy(index.begin(), index.end(), ib);
    rtcCommitGeometry(g);
    rtcAttachGeometry(es, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(es);
  res.build_ms = ms_since(t_build);

  struct Candidate {
    int px, py, s;
    double depth;
    bool covered;      // by something farther (a crack shows what is behind)
    uint32_t prim;     // the true surface's primitive there
    float nx, ny, nz;  // its geometric normal there
    float dx, dy;      // the ray's direction (z = 1)
  };
  struct Local {
    uint64_t rc = 0, pc = 0, ro = 0, po = 0, both = 0;
    double sum = 0, sum2 = 0, max = 0;
    std::vector<Candidate> candidates;
  };
  tbb::enumerable_thread_specific<Local> locals;
  const int W = d.info.width, spp = d.info.sampler.spp();
  const size_t row_samples = size_t(W) * size_t(spp);
  const auto t_trace = Clock::now();
  tbb::parallel_for(
      tbb::blocked_range<int>(0, d.info.height), [&](const tbb::blocked_range<int>& rows) {
        Local& L = locals.local();
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        for (int py = rows.begin(); py != rows.end(); ++py) {
          for (size_t c0 = 0; c0 < row_samples; c0 += 16) {
            const int m = int(std::min<size_t>(16, row_samples - c0));
            for (int k = 0; k < 16; ++k) {
              valid[k] = k < m ? -1 : 0;
              const size_t local = c0 + size_t(k < m ? k : 0);
              const SampleRecord sr = make_sample(d.info.sampler, int(local / size_t(spp)), py,
                                                  int(local % size_t(spp)));
              set_eye_ray(rh, k, cam, double(sr.x) / kSubpixel, double(sr.y) / kSubpixel, near_clip,
                          far_clip);
            }
            rtcIntersect16(valid, es, &ctx, &rh);
            for (int k = 0; k < m; ++k) {
              const SampleDumpRecord& s = d.samples[size_t(py) * row_samples + c0 + size_t(k)];
              const bool rhit = s.key != kEmptyKey;
              const bool phit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
              L.rc += rhit;
              L.pc += phit;
              L.ro += rhit && !phit;
              L.po += phit && !rhit;
              if (phit && (!rhit || key_depth(s.key) >
                                        double(rh.ray.tfar[k]) * (1 + opt.hole_depth_tolerance))) {
                const size_t local = c0 + size_t(k);
                L.candidates.push_back({int(local / size_t(spp)), py, int(local % size_t(spp)),
                                        double(rh.ray.tfar[k]), rhit, tri_prim[rh.hit.primID[k]],
                                        rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k],
                                        rh.ray.dir_x[k], rh.ray.dir_y[k]});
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
          }
        }
      });
  res.trace_ms = ms_since(t_trace);
  double sum = 0, sum2 = 0;
  for (const Local& L : locals) {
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
  // Holes: a candidate is one if every probe around it hits the true surface at a nearby
  // depth (no silhouette or boundary of it within the band).
  std::vector<Candidate> candidates;
  for (const Local& L : locals)
    candidates.insert(candidates.end(), L.candidates.begin(), L.candidates.end());
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.py != b.py ? a.py < b.py : a.px != b.px ? a.px < b.px : a.s < b.s;
  });
  res.hole_candidates = candidates.size();
  const double band = opt.hole_band_pixels;
  for (const Candidate& c : candidates) {
    const SampleRecord sr = make_sample(d.info.sampler, c.px, c.py, c.s);
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (int k = 0; k < 16; ++k) {
      const double angle = 2 * 3.14159265358979323846 * (k % 8) / 8;
      const double radius = k < 8 ? band : band * 0.5;
      valid[k] = -1;
      set_eye_ray(rh, k, cam, double(sr.x) / kSubpixel + radius * std::cos(angle),
                  double(sr.y) / kSubpixel + radius * std::sin(angle), near_clip, far_clip);
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect16(valid, es, &ctx, &rh);
    // Each probe must hit where the tangent plane at the centre predicts (to second order on
    // a smooth surface; a silhouette, a fold or a boundary within the band breaks it).
    const Vec3<double> ng(c.nx, c.ny, c.nz);
    const Vec3<double> hit =
        (perspective ? Vec3<double>(c.dx, c.dy, 1) * c.depth : Vec3<double>(0, 0, c.depth));
    bool interior = true;
    for (int k = 0; k < 16 && interior; ++k) {
      if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
        interior = false;
        break;
      }
      const Vec3<double> org(rh.ray.org_x[k], rh.ray.org_y[k], rh.ray.org_z[k]);
      const Vec3<double> dir(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]);
      const double denom = dot(ng, dir);
      if (!(std::fabs(denom) > 1e-6 * length(ng) * length(dir))) {
        interior = false;
        break;
      }
      const double t_plane = dot(ng, hit - org) / denom;
      interior = std::fabs(double(rh.ray.tfar[k]) - t_plane) <= opt.hole_continuity * c.depth;
    }
    if (!interior) continue;
    ++res.holes;
    (c.covered ? res.holes_covered_behind : res.holes_uncovered) += 1;
    if (res.hole_samples.size() < 64) res.hole_samples.push_back({c.px, c.py, c.s, c.prim});
  }
  rtcReleaseScene(es);
  rtcReleaseDevice(device);
  return res;
}

}  // namespace reyes
