// Fixture expectations: regions of the frame and the bounds their pixels must keep. See
// expectations.h and docs/verification.md.
#include "reyes/compare/expectations.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace reyes {

namespace {

// A region of the frame in normalized coordinates: x by the width, y by the height (y down, as
// the raster), disc radii by the height, shrunk by a margin in pixels (the pixel filter's
// reach is in pixels, whatever the resolution; a negative margin grows it). A pixel belongs
// to it when its whole square does.
struct Region {
  enum Kind { kFrame, kRect, kDisc, kOutsideDisc } kind = kFrame;
  double a[4] = {0, 0, 1, 1};
  double margin[4] = {0, 0, 0, 0};  // pixels: left, top, right, bottom (a disc uses [0])

  bool holds(int x, int y, int width, int height) const {
    switch (kind) {
      case kFrame:
        return true;
      case kRect:
        return x >= a[0] * width + margin[0] && x + 1 <= a[2] * width - margin[2] &&
               y >= a[1] * height + margin[1] && y + 1 <= a[3] * height - margin[3];
      case kDisc:
      case kOutsideDisc: {
        const double cx = a[0] * width, cy = a[1] * height;
        const double r = a[2] * height + (kind == kDisc ? -margin[0] : margin[0]);
        // Farthest and nearest points of the pixel square from the centre.
        const double fx = std::max(std::fabs(x - cx), std::fabs(x + 1 - cx));
        const double fy = std::max(std::fabs(y - cy), std::fabs(y + 1 - cy));
        const double nx = std::max({0.0, x - cx, cx - (x + 1)});
        const double ny = std::max({0.0, y - cy, cy - (y + 1)});
        return kind == kDisc ? fx * fx + fy * fy <= r * r : nx * nx + ny * ny >= r * r;
      }
    }
    return false;
  }
};

Region parse_region(const nlohmann::json& e, const std::string& where) {
  Region r;
  if (!e.contains("region")) return r;
  const nlohmann::json& j = e["region"];
  const std::pair<const char*, Region::Kind> kinds[] = {
      {"rect", Region::kRect}, {"disc", Region::kDisc}, {"outside_disc", Region::kOutsideDisc}};
  for (const auto& [name, kind] : kinds) {
    if (!j.contains(name)) continue;
    const nlohmann::json& v = j[name];
    const size_t n = kind == Region::kRect ? 4 : 3;
    if (!v.is_array() || v.size() != n)
      throw ExpectationError(where + ": region \"" + name + "\" needs " + std::to_string(n) +
                             " numbers");
    r.kind = kind;
    for (size_t i = 0; i < n; ++i) r.a[i] = v[i].get<double>();
    if (j.contains("margin_pixels")) {
      const nlohmann::json& m = j["margin_pixels"];
      if (m.is_number()) {
        for (double& x : r.margin) x = m.get<double>();
      } else if (m.is_array() && m.size() == 4) {
        for (size_t i = 0; i < 4; ++i) r.margin[i] = m[i].get<double>();
      } else {
        throw ExpectationError(where +
                               ": margin_pixels must be a number or [left, top, right, "
                               "bottom]");
      }
    }
    return r;
  }
  throw ExpectationError(where +
                         ": region must be {\"rect\": [x0, y0, x1, y1]}, {\"disc\": "
                         "[cx, cy, r]} or {\"outside_disc\": [cx, cy, r]}");
}

ExpectationResult check_one(const nlohmann::json& e, const Image& im, const std::string& where) {
  ExpectationResult r;
  r.name = e.value("name", std::string("(unnamed)"));
  r.why = e.value("why", std::string());
  const Region region = parse_region(e, where);
  const int alpha = im.channel_index("A");
  if (alpha < 0) throw ExpectationError(where + ": the image has no A channel");
  std::vector<std::pair<int, int>> pixels;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (region.holds(x, y, im.width, im.height)) pixels.emplace_back(x, y);
  char b[300];
  if (pixels.empty()) {  // a region drawn for finer frames: not applicable at this size
    r.applicable = false;
    r.passed = true;
    std::snprintf(b, sizeof b, "not applicable: the region holds no whole pixel at %dx%d", im.width,
                  im.height);
    r.detail = b;
    return r;
  }
  if (e.contains("covered_fraction")) {
    const nlohmann::json& f = e["covered_fraction"];
    uint64_t covered = 0;
    for (const auto& [x, y] : pixels) covered += im.at(x, y, alpha) > 0;
    r.checked = pixels.size();
    r.measured = double(covered) / double(pixels.size());
    const double lo = f.value("min", 0.0), hi = f.value("max", 1.0);
    r.failing = r.measured < lo || r.measured > hi ? 1 : 0;
    r.passed = r.failing == 0;
    std::snprintf(b, sizeof b, "covered fraction %.6g (%llu of %zu pixels), expected [%g, %g]",
                  r.measured, (unsigned long long)covered, pixels.size(), lo, hi);
    r.detail = b;
    return r;
  }
  if (!e.contains("channel"))
    throw ExpectationError(where +
                           ": needs \"channel\" with \"min\"/\"max\", or "
                           "\"covered_fraction\"");
  const std::string channel = e["channel"].get<std::string>();
  const int c = im.channel_index(channel);
  if (c < 0) throw ExpectationError(where + ": the image has no channel " + channel);
  const double lo = e.value("min", -INFINITY), hi = e.value("max", INFINITY);
  // covered_only: pixels with a covered sample of their own (their Z is finite; alpha alone
  // also counts the neighbours' samples the filter reaches). fully_covered_only: pixels whose
  // alpha is 1 (every sample the filter weighs is covered).
  const bool covered_only = e.value("covered_only", false);
  const bool fully_covered_only = e.value("fully_covered_only", false);
  const int z = im.channel_index("Z");
  if (covered_only && z < 0) throw ExpectationError(where + ": covered_only needs a Z channel");
  double worst_excess = -1;
  for (const auto& [x, y] : pixels) {
    if (covered_only && !(im.at(x, y, z) < 3.4e38f)) continue;
    if (fully_covered_only && im.at(x, y, alpha) != 1.0f) continue;
    ++r.checked;
    const float v = im.at(x, y, c);
    if (v >= lo && v <= hi) continue;  // NaN fails
    const double excess = std::isnan(v) ? INFINITY : std::max(lo - v, v - hi);
    if (r.failing++ == 0) r.first_x = x, r.first_y = y, r.first_value = v;
    if (excess > worst_excess) worst_excess = excess, r.measured = v;
  }
  if (r.checked == 0)
    throw ExpectationError(where + ": no covered pixel in its region to check " + channel);
  r.passed = r.failing == 0;
  std::snprintf(b, sizeof b, "%s in [%g, %g] over %llu pixels: %llu outside", channel.c_str(), lo,
                hi, (unsigned long long)r.checked, (unsigned long long)r.failing);
  r.detail = b;
  if (r.failing) {
    std::snprintf(b, sizeof b, "; first at (%d,%d) = %.7g, worst %.7g", r.first_x, r.first_y,
                  double(r.first_value), r.measured);
    r.detail += b;
  }
  return r;
}

}  // namespace

std::vector<ExpectationResult> check_expectations(const nlohmann::json& spec, const Image& image,
                                                  const std::string& source) {
  if (!spec.contains("expectations") || !spec["expectations"].is_array())
    throw ExpectationError(source + ": no \"expectations\" array");
  std::vector<ExpectationResult> out;
  size_t i = 0;
  for (const nlohmann::json& e : spec["expectations"]) {
    const std::string where =
        source + ": expectation " + std::to_string(i++) + " (" + e.value("name", "") + ")";
    try {
      out.push_back(check_one(e, image, where));
    } catch (const nlohmann::json::exception& ex) {
      throw ExpectationError(where + ": " + ex.what());
    }
  }
  return out;
}

nlohmann::json expectations_to_json(const std::vector<ExpectationResult>& results) {
  nlohmann::json a = nlohmann::json::array();
  for (const ExpectationResult& r : results) {
    nlohmann::json j = {{"name", r.name},
                        {"passed", r.passed},
                        {"checked", r.checked},
                        {"failing", r.failing},
                        {"detail", r.detail}};
    if (!r.why.empty()) j["why"] = r.why;
    if (r.first_x >= 0) j["first_failing_pixel"] = {r.first_x, r.first_y, r.first_value};
    a.push_back(j);
  }
  return a;
}

}  // namespace reyes
