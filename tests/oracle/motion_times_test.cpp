// Time interpolation between motion keys against the closed form of the motion, at times and
// key placements that break the symmetries a sample at the shutter's middle or keys placed
// evenly have (where the weights taken the wrong way round change nothing): object keys on
// part of the shutter ([0 0.25], [0.3 0.9]), three and four keys, and the camera moving on
// other times than the object. Every motion here is a translation, so a vertex's camera-space
// position at time t is its key-0 position plus the object's and the camera's offsets at t,
// written here from the RIB's numbers; the renderer's keys (its dump) interpolated at t by
// the shared motion_segment/interpolate_keys must equal it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "reyes/core/motion.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {
namespace {

// A translation along x given at key times: its offset at t (clamped to the keys' range,
// linear between keys).
struct MovingX {
  std::vector<double> times, x;
  double at(double t) const {
    if (times.size() == 1 || t <= times.front()) return x.front();
    if (t >= times.back()) return x.back();
    size_t i = 0;
    while (t > times[i + 1]) ++i;
    return x[i] + (x[i + 1] - x[i]) * (t - times[i]) / (times[i + 1] - times[i]);
  }
  std::string rib(const std::string& indent, double y, double z) const {
    const auto translate = [&](double v) {
      return "Translate " + std::to_string(v) + " " + std::to_string(y) + " " + std::to_string(z);
    };
    if (times.size() == 1) return indent + translate(x[0]) + "\n";  // not moving
    std::string s = indent + "MotionBegin [";
    for (size_t k = 0; k < times.size(); ++k) s += (k ? " " : "") + std::to_string(times[k]);
    s += "]\n";
    for (double v : x) s += indent + "  " + translate(v) + "\n";
    return s + indent + "MotionEnd\n";
  }
};

struct MotionCase {
  const char* name;
  MovingX camera, object;
  std::vector<float> frame_keys;  // the union of all, normalized to the [0 1] shutter
  // Another primitive moving on its own times (not checked): its keys become frame keys the
  // checked one is resampled at, between its own keys.
  MovingX other = {{0}, {0}};
};

void check_case(const MotionCase& c) {
  SCOPED_TRACE(c.name);
  const std::string rib =
      "Format 48 48 1\nShutter 0 1\nProjection \"perspective\" \"fov\" [40]\n" +
      c.camera.rib("", 0, 6) + "WorldBegin\n  AttributeBegin\n" + c.object.rib("  ", 0, 0) +
      "  Patch \"bilinear\" \"P\" [-1 -1 0  1 -1 0  -1 1 0  1 1 0]\n"
      "  AttributeEnd\n" +
      (c.other.times.size() > 1
           ? c.other.rib("  ", 1.6, 0) +
                 "  Patch \"bilinear\" \"P\" [-0.3 -0.3 0  0.3 -0.3 0  -0.3 0.3 0  "
                 "0.3 0.3 0]\n"
           : std::string()) +
      "WorldEnd\n";
  const Scene scene = parse_rib_string(rib, std::string(c.name) + ".rib");
  const MotionKeys keys = frame_motion(scene).keys;
  ASSERT_EQ(keys.count, int(c.frame_keys.size()));
  for (size_t k = 0; k < c.frame_keys.size(); ++k) EXPECT_EQ(keys.time[k], c.frame_keys[k]);
  RenderSettings s;
  s.keep_stage_data = true;
  const StageData d = render_cpu(scene, s).stages;
  const size_t n = d.P.size() / 3;
  ASSERT_GT(n, 0u);
  const int slots = d.info.motion_slots();
  ASSERT_EQ(d.P_later.size(), size_t(slots - 1) * n * 3);
  // The first primitive's vertices (the other one's grids aside).
  std::vector<bool> checked(n, false);
  for (const GridHeader& g : d.grids)
    if (g.prim_id == 0)
      for (size_t v = 0; v < size_t(g.nu + 1) * (g.nv + 1); ++v)
        checked[g.vertex_offset + v] = true;
  ASSERT_GT(std::count(checked.begin(), checked.end(), true), 100);
  const double offset0 = c.camera.at(0) + c.object.at(0);
  double worst = 0;
  for (double t : {0.0, 0.05, 0.1, 0.2, 0.25, 0.3, 0.45, 0.6, 0.75, 0.9, 0.97, 1.0}) {
    int seg = 0;
    float w = 0;
    motion_segment(d.info.motion, float(t), seg, w);
    const double dx = c.camera.at(t) + c.object.at(t) - offset0;
    for (size_t v = 0; v < n; v += 7) {
      if (!checked[v]) continue;
      Vec3<double> key[kMaxMotionKeys];
      key[0] = Vec3<double>(d.P[3 * v], d.P[3 * v + 1], d.P[3 * v + 2]);
      for (int k = 1; k < slots; ++k) {
        const double* p = &d.P_later[((size_t(k) - 1) * n + v) * 3];
        key[k] = Vec3<double>(p[0], p[1], p[2]);
      }
      Vec3<double> at;
      if (slots == 2) {
        const Vec3<double> two[2] = {key[0], key[1]};
        at = interpolate_keys<2>(two, seg, w);
      } else {
        at = interpolate_keys<4>(key, seg, w);
      }
      // Camera space: the translations add (x right), y and z stay.
      worst = std::max({worst, std::fabs(at.x - (key[0].x + dx)), std::fabs(at.y - key[0].y),
                        std::fabs(at.z - key[0].z)});
    }
  }
  EXPECT_LT(worst, 2e-6);
}

TEST(MotionTimes, InterpolationBetweenKeysIsTheMotionsClosedForm) {
  const MotionCase cases[] = {
      {"object keys on the first quarter", {{0}, {0}}, {{0, 0.25}, {0, 1}}, {0, 0.25f, 1}},
      {"object keys inside the shutter", {{0}, {0}}, {{0.3, 0.9}, {0, 1.5}}, {0, 0.3f, 0.9f, 1}},
      {"three uneven object keys", {{0}, {0}}, {{0, 0.2, 1}, {0, 1, 0.5}}, {0, 0.2f, 1}},
      {"four object keys", {{0}, {0}}, {{0, 0.1, 0.7, 1}, {0, 0.8, -0.4, 0.2}}, {0, 0.1f, 0.7f, 1}},
      {"camera and object on other times", {{0, 1}, {0, 0.6}}, {{0, 0.25}, {0, 1}}, {0, 0.25f, 1}},
      {"camera late, object early",
       {{0.5, 1}, {0, -0.8}},
       {{0, 0.4}, {0, 0.9}},
       {0, 0.4f, 0.5f, 1}},
      {"another object's key inside this one's",
       {{0}, {0}},
       {{0, 1}, {0, 1.2}},
       {0, 0.35f, 1},
       {{0, 0.35}, {0, 0.5}}},
  };
  for (const MotionCase& c : cases) check_case(c);
}

}  // namespace
}  // namespace reyes
