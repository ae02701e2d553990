// MotionBegin/MotionEnd, Shutter and DepthOfField, and how transform and geometry requests
// inside a motion block fill one key each (RenderMan semantics: the block holds one request
// per time, all of the same kind).
#include <cmath>

#include "parser_state.h"
#include "reyes/core/motion.h"

namespace reyes::rib {

bool moving_geometry(const std::string& request) {
  for (const char* name : {"Patch", "PatchMesh", "Sphere", "Cylinder", "Cone", "Disk", "Paraboloid",
                           "Hyperboloid", "Torus", "Polygon", "GeneralPolygon", "PointsPolygons",
                           "PointsGeneralPolygons", "NuPatch", "SubdivisionMesh"})
    if (request == name) return true;
  return false;
}

bool motion_capable(const std::string& request) {
  for (const char* name : {"Translate", "Rotate", "Scale", "ConcatTransform", "Transform"})
    if (request == name) return true;
  return moving_geometry(request);
}

size_t Parser::motion_key(const Request& r) {
  MotionBlock& m = *motion_;
  if (m.next == 0) m.request = r.name;
  if (r.name != m.request)
    fail_at(r, "mismatched requests inside MotionBegin at " + m.file + ":" +
                   std::to_string(m.line) + ": " + r.name + " after " + m.request +
                   " (a motion block holds one request per time, all of the same kind)");
  if (m.next >= m.times.size())
    fail_at(r, "too many requests inside MotionBegin " + describe_times(m.times) + " at " + m.file +
                   ":" + std::to_string(m.line) + ": expected " + std::to_string(m.times.size()) +
                   ", one per time");
  return m.next++;
}

void Parser::concat_transform(const Request& r,
                              const std::function<glm::dmat4(const glm::dmat4&)>& then) {
  if (!in_motion()) {
    for (glm::dmat4& k : ctm.keys) k = then(k);
    return;
  }
  const size_t key = motion_key(r);
  const std::vector<double>& times = motion_->times;
  if (!ctm.moving()) {
    ctm.keys.assign(times.size(), ctm.keys[0]);
    ctm.times = times;
  } else if (ctm.times != times) {
    fail_at(r, "MotionBegin " + describe_times(times) + " at " + motion_->file + ":" +
                   std::to_string(motion_->line) + " moves a transform that already moves at " +
                   describe_times(ctm.times) + ": moving transforms must share their times");
  }
  ctm.keys[key] = then(ctm.keys[key]);
}

void Parser::set_transform(const Request& r, const glm::dmat4& m) {
  if (!in_motion()) {
    ctm = MovingMatrix{};
    ctm.keys[0] = m;
    return;
  }
  const size_t key = motion_key(r);
  if (key == 0) {
    ctm.times = motion_->times;
    ctm.keys.assign(motion_->times.size(), m);
  }
  ctm.keys[key] = m;
}

void Parser::begin_motion(const Request& r, std::vector<double> times) {
  // (A MotionBegin inside another is refused by Parser::run: it is not motion_capable.)
  if (times.size() < 2)
    fail_at(r, "MotionBegin needs at least two times, got " + describe_times(times));
  if (times.size() > size_t(kMaxMotionKeys))
    fail_at(r, "MotionBegin with " + std::to_string(times.size()) + " times: at most " +
                   std::to_string(kMaxMotionKeys) + " motion keys are supported");
  for (size_t i = 1; i < times.size(); ++i)
    if (!(times[i] > times[i - 1]))
      fail_at(r, "MotionBegin times must increase, got " + describe_times(times));
  MotionBlock m;
  m.times = std::move(times);
  m.file = r.file;
  m.line = r.line;
  m.column = r.column;
  m.geometry.patches.resize(m.times.size());
  m.geometry.uv.resize(m.times.size());
  motion_ = std::move(m);
  motion_subdivision_level = -1;
}

void Parser::end_motion(const Request& r) {
  if (!in_motion()) fail_at(r, "MotionEnd without MotionBegin");
  const MotionBlock m = std::move(*motion_);
  motion_.reset();
  if (m.next != m.times.size())
    fail_at(r, "MotionBegin " + describe_times(m.times) + " at " + m.file + ":" +
                   std::to_string(m.line) + " holds " + std::to_string(m.next) + " request(s); " +
                   "expected " + std::to_string(m.times.size()) + ", one per time");
  if (!moving_geometry(m.request)) return;  // a moving transform: nothing to make
  const MovingGeometry& g = m.geometry;
  for (size_t k = 1; k < g.patches.size(); ++k)
    if (g.patches[k].size() != g.patches[0].size() || g.uv[k] != g.uv[0])
      fail_at(r, "the " + m.request + " requests inside MotionBegin at " + m.file + ":" +
                     std::to_string(m.line) + " differ in their patch count or mesh size " +
                     "(key 0: " + std::to_string(g.patches[0].size()) + " patch(es), key " +
                     std::to_string(k) + ": " + std::to_string(g.patches[k].size()) + ")");
  for (size_t i = 0; i < g.patches[0].size(); ++i) {
    std::vector<BezierPatch<double>> keys;
    for (const auto& key : g.patches) keys.push_back(key[i]);
    const float* uv = &g.uv[0][i * 4];
    add_primitive(r, m.times, keys, uv[0], uv[1], uv[2], uv[3],
                  i < g.variables.size() ? &g.variables[i] : nullptr);
  }
}

namespace {

void motion_begin(Parser& p, const Request& r) {
  ArgReader a(r);
  const Value* v = a.peek();
  if (!v || !v->is_numeric() || !v->is_array)
    fail_at(r, "MotionBegin expects an array of times, e.g. MotionBegin [0 1]");
  std::vector<double> times = v->numbers;
  a.numbers(times.size(), "times");
  a.finish();
  p.begin_motion(r, std::move(times));
}

void motion_end(Parser& p, const Request& r) {
  ArgReader(r).finish();
  p.end_motion(r);
}

void shutter(Parser& p, const Request& r) {
  ArgReader a(r);
  const double open = a.number("opentime"), close = a.number("closetime");
  a.finish();
  if (close < open) fail_at(r, "Shutter closes before it opens (close < open)");
  if (!p.options_allowed(r)) return;
  p.scene.options.shutter_open = open;
  p.scene.options.shutter_close = close;
}

// RI_INFINITY (ri.h) and anything past it: an infinitely small aperture, a pinhole.
constexpr double kInfiniteFstop = 1e30;

void depth_of_field(Parser& p, const Request& r) {
  ArgReader a(r);
  RenderOptions& o = p.scene.options;
  if (a.at_end()) {  // DepthOfField with no arguments: a pinhole again
    if (p.options_allowed(r)) o.fstop = 0;
    return;
  }
  const double fstop = a.number("fstop"), focal_length = a.number("focallength"),
               focal_distance = a.number("focaldistance");
  a.finish();
  if (!(fstop > 0)) fail_at(r, "DepthOfField: the f-stop must be positive");
  if (!(focal_length > 0)) fail_at(r, "DepthOfField: the focal length must be positive");
  if (!(focal_distance > 0)) fail_at(r, "DepthOfField: the focal distance must be positive");
  if (!p.options_allowed(r)) return;
  o.fstop = fstop >= kInfiniteFstop ? 0 : fstop;
  o.focal_length = focal_length;
  o.focal_distance = focal_distance;
}

}  // namespace

void add_motion_handlers(HandlerTable& t) {
  t["MotionBegin"] = motion_begin;
  t["MotionEnd"] = motion_end;
  t["Shutter"] = shutter;
  t["DepthOfField"] = depth_of_field;
}

}  // namespace reyes::rib
