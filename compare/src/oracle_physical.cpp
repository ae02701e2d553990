// The physical check: Embree on the scene's original Bezier patches, finely tessellated in
// raster space, one ray per sample, against the dump's sample buffer. It measures the
// geometric error of the Reyes approximation (dicing, fixed-point snapping), not a bug.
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
#include "reyes/core/records.h"
#include "reyes/core/sampler.h"

namespace reyes {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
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

  const auto t_build = Clock::now();
  std::vector<float> verts;
  std::vector<uint32_t> index;
  const int row = n + 1;
  for (const Primitive& prim : scene.primitives) {
    const uint32_t base = uint32_t(verts.size() / 3);
    std::vector<Vec3<double>> r(size_t(row) * size_t(row));
    std::vector<char> ok(r.size());
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const PatchSample<double> ps = evaluate_patch(prim.patch, double(i) / n, double(j) / n);
        const size_t k = size_t(j) * size_t(row) + size_t(i);
        ok[k] = cam.projection == Projection::kOrthographic || ps.P.z > cam.near_clip * 0.5;
        r[k] = ok[k] ? project_to_raster(cam, ps.P) : Vec3<double>(0, 0, 0);
        verts.push_back(float(r[k].x));
        verts.push_back(float(r[k].y));
        verts.push_back(float(r[k].z));
      }
    const bool sides_one = prim.sides == 1, flip = prim.flip_normal;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int c[4] = {j * row + i, j * row + i + 1, (j + 1) * row + i + 1, (j + 1) * row + i};
        for (int tri = 0; tri < 2; ++tri) {
          int idx[3] = {c[0], tri == 0 ? c[1] : c[2], tri == 0 ? c[2] : c[3]};
          if (flip) std::swap(idx[1], idx[2]);
          if (!ok[size_t(idx[0])] || !ok[size_t(idx[1])] || !ok[size_t(idx[2])]) {
            ++res.skipped_triangles;
            continue;
          }
          const Vec3<double>&a = r[size_t(idx[0])], &b = r[size_t(idx[1])], &cc = r[size_t(idx[2])];
          // Same orientation convention as the rasterizer's edge function (y down).
          const double area = (b.x - a.x) * (cc.y - a.y) - (b.y - a.y) * (cc.x - a.x);
          if (area == 0 || (sides_one && area < 0)) {
            ++res.skipped_triangles;
            continue;
          }
          for (int k = 0; k < 3; ++k) index.push_back(base + uint32_t(idx[k]));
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

  struct Local {
    uint64_t rc = 0, pc = 0, ro = 0, po = 0, both = 0;
    double sum = 0, sum2 = 0, max = 0;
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
              oracle_detail::set_sample_ray(rh, k, sr, near_clip, far_clip);
              rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
              rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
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
  rtcReleaseScene(es);
  rtcReleaseDevice(device);
  return res;
}

}  // namespace reyes
