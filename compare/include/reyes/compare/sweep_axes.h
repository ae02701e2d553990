// The axes `reyes sweep` can vary: each is one entry of a table (name, what it means, how a
// value is checked and applied to a scene and its render settings). The sweep, its cache keys,
// report columns and --help all read the table, so a new switch becomes an axis by adding one
// entry to sweep_axes.cpp (see the comment there).
#pragma once

#include <string>
#include <vector>

#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace reyes {

struct SweepAxis {
  const char* name;         // as typed after --axis, e.g. "shading_rate"
  const char* description;  // one line for --help
  const char* accepted;     // what values it takes, for --help and error messages
  // The value in canonical form ("0.50" -> "0.5"), so one setting has one cache key. Throws
  // std::invalid_argument saying what the axis accepts.
  std::string (*canonical)(const std::string& value);
  // Sets the value on a scene already loaded with the command line's overrides and on the
  // settings of one backend.
  void (*apply)(const std::string& canonical_value, Scene& scene, RenderSettings& settings);
};

// Every axis, in the order points list them.
const std::vector<SweepAxis>& sweep_axes();
// nullptr when there is no such axis.
const SweepAxis* find_sweep_axis(const std::string& name);

// One axis with the values a sweep takes along it (canonical, duplicates removed).
struct SweepAxisValues {
  std::string name;
  std::vector<std::string> values;
};

// Parses "NAME=V1,V2,...". Throws std::invalid_argument naming the axis or value at fault
// (an unknown axis lists the known ones).
SweepAxisValues parse_axis_spec(const std::string& spec);

// The sweep when no --axis is given: shading rate 4,1,0.25 x spp 1,4,16 x rasterizer
// bbox,nearest (18 points a backend); for a scene with motion blur or depth of field
// (`sampled_3d`, which has no nearest-neighbour fill) the sampler coherent,random,repetitive
// takes the rasterizer's place.
std::vector<SweepAxisValues> default_sweep_axes(bool sampled_3d = false);

// Sorts axes into table order and refuses an axis given twice.
std::vector<SweepAxisValues> normalise_axes(std::vector<SweepAxisValues> axes);

// The --help text listing every axis.
std::string sweep_axes_help();

}  // namespace reyes
