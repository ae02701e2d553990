// The sweep's axis table. To add an axis
// add one entry to kAxes below: a name, a description, the accepted values, a canonical() that
// checks and normalises a value (reuse canonical_positive_number, canonical_int_in or
// canonical_choice), and an apply() that sets it on the scene or the settings. Nothing else
// changes: the sweep, its cache keys, points.csv and report.html pick it up.
#include "reyes/compare/sweep_axes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "reyes/compare/pixel_samples.h"

namespace reyes {

namespace {

std::string format_number(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

double parse_number(const std::string& v, const char* accepted) {
  size_t used = 0;
  double d = 0;
  try {
    d = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != v.size() || !std::isfinite(d))
    throw std::invalid_argument("'" + v + "' is not " + accepted);
  return d;
}

std::string canonical_positive_number(const std::string& v) {
  const char* accepted = "a number > 0";
  const double d = parse_number(v, accepted);
  if (!(d > 0)) throw std::invalid_argument("'" + v + "' is not " + accepted);
  return format_number(d);
}

std::string canonical_int_in(const std::string& v, int lo, int hi, const char* accepted) {
  const double d = parse_number(v, accepted);
  if (d != std::floor(d) || d < lo || d > hi)
    throw std::invalid_argument("'" + v + "' is not " + accepted);
  return std::to_string(int(d));
}

std::string canonical_spp(const std::string& v) {
  return canonical_int_in(v, 1, 1024, "an integer from 1 to 1024");
}

std::string canonical_grid_size(const std::string& v) {
  return canonical_int_in(v, 1, 1 << 20, "an integer from 1 to 1048576");
}

std::string canonical_choice(const std::string& v, const std::vector<std::string>& choices) {
  if (std::find(choices.begin(), choices.end(), v) != choices.end()) return v;
  std::string list;
  for (const std::string& c : choices) list += (list.empty() ? "" : ", ") + c;
  throw std::invalid_argument("'" + v + "' is not one of " + list);
}

std::string canonical_raster(const std::string& v) {
  return canonical_choice(v, {"bbox", "nearest"});
}

std::string canonical_fraction(const std::string& v) {
  const char* accepted = "a number from 0 to 1";
  const double d = parse_number(v, accepted);
  if (!(d >= 0 && d <= 1)) throw std::invalid_argument("'" + v + "' is not " + accepted);
  return format_number(d);
}

std::string canonical_sampler(const std::string& v) {
  return canonical_choice(v, {"coherent", "random", "repetitive"});
}

std::string canonical_repeat_tile(const std::string& v) {
  return canonical_int_in(v, 1, 64, "an integer from 1 to 64");
}

std::string canonical_precision(const std::string& v) {
  return canonical_choice(v, {"float", "double"});
}

// "TYPE" (the RenderMan default width of the type) or "TYPE:W" (W x W pixels).
struct FilterValue {
  FilterType type;
  float width;
};

FilterValue parse_filter(const std::string& v) {
  const size_t colon = v.find(':');
  const std::string type = v.substr(0, colon);
  canonical_choice(type, {"box", "triangle", "gaussian", "catmull-rom"});
  FilterValue f{FilterType::kGaussian, 2.0f};
  if (type == "box") f.type = FilterType::kBox;
  if (type == "triangle") f.type = FilterType::kTriangle;
  if (type == "catmull-rom") f = {FilterType::kCatmullRom, 4.0f};
  if (colon != std::string::npos)
    f.width = float(parse_number(canonical_positive_number(v.substr(colon + 1)), "a width"));
  return f;
}

std::string canonical_dicing(const std::string& v) {
  return canonical_choice(v, {"watertight", "per-leaf"});
}

std::string canonical_filter(const std::string& v) {
  const FilterValue f = parse_filter(v);
  return v.substr(0, v.find(':')) + ":" + format_number(f.width);
}

const std::vector<SweepAxis> kAxes = {
    {"shading_rate", "micropolygon area in pixels (ShadingRate)", "a number > 0",
     canonical_positive_number,
     [](const std::string& v, Scene& scene, RenderSettings&) {
       scene.options.shading_rate = std::stof(v);
     }},
    {"spp", "samples per pixel (PixelSamples, the most square strata)", "an integer from 1 to 1024",
     canonical_spp,
     [](const std::string& v, Scene& scene, RenderSettings&) {
       strata_for_spp(std::stoi(v), scene.options.pixel_samples_x, scene.options.pixel_samples_y);
     }},
    {"raster", "rasterizer: bbox (precise) or nearest (nearest-neighbour fill)", "bbox, nearest",
     canonical_raster,
     [](const std::string& v, Scene&, RenderSettings& s) {
       s.rasterizer = v == "nearest" ? Rasterizer::kNearest : Rasterizer::kBoundingBox;
     }},
    {"precision", "scalar type of the geometry pipeline (double: CPU only)", "float, double",
     canonical_precision,
     [](const std::string& v, Scene&, RenderSettings& s) {
       s.precision = v == "double" ? Precision::kDouble : Precision::kFloat;
     }},
    {"sampler", "how motion-blur times and lens positions are shared across pixels (--sampler)",
     "coherent, random, repetitive", canonical_sampler,
     [](const std::string& v, Scene&, RenderSettings& s) {
       s.time_lens = v == "coherent"     ? TimeLensStrategy::kCoherent
                     : v == "repetitive" ? TimeLensStrategy::kRepetitive
                                         : TimeLensStrategy::kRandom;
     }},
    {"repeat_tile", "tile size in pixels of the repetitive sampler (--repeat-tile)",
     "an integer from 1 to 64", canonical_repeat_tile,
     [](const std::string& v, Scene&, RenderSettings& s) { s.repeat_tile = std::stoi(v); }},
    {"shutter", "fraction of the scene's shutter interval kept open (0: no motion blur)",
     "a number from 0 to 1", canonical_fraction,
     [](const std::string& v, Scene& scene, RenderSettings&) {
       RenderOptions& o = scene.options;
       o.shutter_close = o.shutter_open + (o.shutter_close - o.shutter_open) * std::stod(v);
     }},
    {"grid_size", "largest grid in micropolygons (Option \"limits\" \"gridsize\")",
     "an integer from 1 to 1048576", canonical_grid_size,
     [](const std::string& v, Scene& scene, RenderSettings&) {
       scene.options.grid_size = std::stoi(v);
     }},
    {"dicing", "watertight (neighbouring grids agree on shared edges) or per-leaf (--dicing)",
     "watertight, per-leaf", canonical_dicing,
     [](const std::string& v, Scene& scene, RenderSettings&) {
       scene.options.crack_free_dicing = v == "watertight";
     }},
    {"displacement", "on (Displacement shaders displace in Dice) or off (--displacement)",
     "on, off",
     [](const std::string& v) {
       return canonical_choice(v, {"on", "off"});
     },
     [](const std::string& v, Scene& scene, RenderSettings&) {
       scene.options.displacement = v == "on";
     }},
    {"filter", "pixel filter (PixelFilter), TYPE or TYPE:WIDTH",
     "box, triangle, gaussian, catmull-rom, optionally :WIDTH in pixels", canonical_filter,
     [](const std::string& v, Scene& scene, RenderSettings&) {
       const FilterValue f = parse_filter(v);
       scene.options.filter.type = f.type;
       scene.options.filter.xwidth = scene.options.filter.ywidth = f.width;
     }},
};

size_t axis_rank(const std::string& name) {
  for (size_t i = 0; i < kAxes.size(); ++i)
    if (name == kAxes[i].name) return i;
  return kAxes.size();
}

}  // namespace

const std::vector<SweepAxis>& sweep_axes() {
  return kAxes;
}

const SweepAxis* find_sweep_axis(const std::string& name) {
  for (const SweepAxis& a : kAxes)
    if (name == a.name) return &a;
  return nullptr;
}

SweepAxisValues parse_axis_spec(const std::string& spec) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--axis '" + spec + "': expected NAME=V1,V2,...");
  SweepAxisValues out;
  out.name = spec.substr(0, eq);
  const SweepAxis* axis = find_sweep_axis(out.name);
  if (!axis) {
    std::string known;
    for (const SweepAxis& a : kAxes) known += (known.empty() ? "" : ", ") + std::string(a.name);
    throw std::invalid_argument("--axis '" + spec + "': unknown axis '" + out.name +
                                "' (known: " + known + ")");
  }
  const std::string list = spec.substr(eq + 1);
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string value = list.substr(start, comma - start);
    start = comma + 1;
    if (value.empty()) throw std::invalid_argument("--axis '" + spec + "': an empty value");
    std::string canonical;
    try {
      canonical = axis->canonical(value);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("--axis " + out.name + ": " + e.what() + " (" + out.name +
                                  " takes " + axis->accepted + ")");
    }
    if (std::find(out.values.begin(), out.values.end(), canonical) == out.values.end())
      out.values.push_back(canonical);
  }
  return out;
}

std::vector<SweepAxisValues> default_sweep_axes(bool sampled_3d) {
  if (sampled_3d)
    return {{"shading_rate", {"4", "1", "0.25"}},
            {"spp", {"1", "4", "16"}},
            {"sampler", {"coherent", "random", "repetitive"}}};
  return {{"shading_rate", {"4", "1", "0.25"}},
          {"spp", {"1", "4", "16"}},
          {"raster", {"bbox", "nearest"}}};
}

std::vector<SweepAxisValues> normalise_axes(std::vector<SweepAxisValues> axes) {
  std::stable_sort(axes.begin(), axes.end(),
                   [](const SweepAxisValues& a, const SweepAxisValues& b) {
                     return axis_rank(a.name) < axis_rank(b.name);
                   });
  for (size_t i = 1; i < axes.size(); ++i)
    if (axes[i].name == axes[i - 1].name)
      throw std::invalid_argument("--axis " + axes[i].name +
                                  " is given twice; list every value in one --axis");
  return axes;
}

std::string sweep_axes_help() {
  std::string s = "Axes (--axis NAME=V1,V2,...):\n";
  for (const SweepAxis& a : kAxes)
    s += "  " + std::string(a.name) + ": " + a.description + "; " + a.accepted + "\n";
  return s;
}

}  // namespace reyes
