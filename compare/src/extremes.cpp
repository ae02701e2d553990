// The extreme-scene families and the float-vs-double measurement of one point. The scenes are
// RIB text read by the real parser, so a family exercises what a user's file would.
#include "reyes/compare/extremes.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "reyes/compare/dump_diff.h"
#include "reyes/compare/image_metrics.h"
#include "reyes/compare/report_files.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {

namespace {

std::string g(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

struct SceneParts {
  double shading_rate = 1;
  double near_clip = 1e-3, far_clip = 1e6;
  double fov_degrees = 40;
  std::string camera;  // transforms before WorldBegin
  std::string object;  // transforms of the patch inside its AttributeBegin
  std::string patch;   // the Patch request
};

// A gently domed bicubic patch over [-1,1]^2 (z bulging by `bulge` toward the camera).
// A domed bicubic patch over [-1, 1]^2; its first row (v = 0) scaled to `edge_width` of its
// width around x = 0 (0: the edge collapses to a point, a pole).
std::string dome_patch(double bulge = 0.3, double edge_width = 1) {
  std::ostringstream o;
  o << "Patch \"bicubic\" \"P\" [";
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const bool inner = (i == 1 || i == 2) && (j == 1 || j == 2);
      const double x = (-1 + 2.0 * j / 3) * (i == 0 ? edge_width : 1.0);
      o << " " << g(x) << " " << g(-1 + 2.0 * i / 3) << " " << g(inner ? -bulge : 0);
    }
  o << " ]\n";
  return o.str();
}

std::string scene_text(const SceneParts& p) {
  std::ostringstream o;
  o << "Format 64 64 1\nPixelSamples 2 2\nShadingRate " << g(p.shading_rate)
    << "\nProjection \"perspective\" \"fov\" [" << g(p.fov_degrees) << "]\nClipping "
    << g(p.near_clip) << " " << g(p.far_clip) << "\n"
    << p.camera << "WorldBegin\n"
    << "  LightSource \"ambientlight\" 1 \"intensity\" [0.1]\n"
    << "  LightSource \"distantlight\" 2 \"intensity\" [1] \"from\" [0 0 0] \"to\" [0.3 -0.4 1]\n"
    << "  AttributeBegin\n    Sides 2\n    Color [0.9 0.6 0.3]\n    Surface \"plastic\"\n"
    << p.object << "    " << p.patch << "  AttributeEnd\nWorldEnd\n";
  return o.str();
}

// For names and messages: 1e-06, 0.001, 1e+07.
std::string short_num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::vector<double> decades(int from, int to) {
  std::vector<double> v;
  for (int e = from; e <= to; ++e) v.push_back(std::pow(10.0, e));
  return v;
}

}  // namespace

const std::vector<ExtremeFamily>& extreme_families() {
  static const std::vector<ExtremeFamily> families = {
      {"translation", "distance from the origin (scene units)",
       "the patch and the camera both moved by (d, 0.7 d, 0.3 d), the camera turned 30 degrees: "
       "the same picture far from the origin",
       decades(0, 7),
       [](double d) {
         SceneParts p;
         const std::string t = g(d) + " " + g(0.7 * d) + " " + g(0.3 * d);
         const std::string minus_t = g(-d) + " " + g(-0.7 * d) + " " + g(-0.3 * d);
         p.camera = "Translate 0 0 3\nRotate 30 0 1 0\nTranslate " + minus_t + "\n";
         p.object = "    Translate " + t + "\n    Rotate -30 0 1 0\n";
         p.patch = dome_patch();
         return scene_text(p);
       }},
      {"depth", "distance from the camera (scene units)",
       "the patch seen from ever farther away through an ever narrower field of view (a "
       "telephoto lens): the same picture, but camera-space depth grows while the patch's "
       "relief stays 0.3 units",
       decades(0, 7),
       [](double d) {
         SceneParts p;
         const double kPi = 3.14159265358979323846;
         p.fov_degrees = 2 * std::atan(1.1 / (d + 3)) * 180 / kPi;
         p.near_clip = 1e-3 * (d + 3);
         p.far_clip = 1e3 * (d + 3);
         p.camera = "Translate 0 0 " + g(d + 3) + "\n";
         p.patch = dome_patch();
         return scene_text(p);
       }},
      {"size", "patch size (scene units)",
       "the patch scaled by s and seen from 3 s (clipping scaled with it): the same picture at "
       "every scale",
       decades(-6, 4),
       [](double s) {
         SceneParts p;
         p.near_clip = 1e-3 * s;
         p.far_clip = 1e6 * s;
         p.camera = "Translate 0 0 " + g(3 * s) + "\n";
         p.object = "    Scale " + g(s) + " " + g(s) + " " + g(s) + "\n";
         p.patch = dome_patch();
         return scene_text(p);
       }},
      {"shading_rate", "shading rate (pixels per micropolygon)",
       "the same patch diced from 100 micropolygons a pixel to one per 1000 pixels", decades(-2, 3),
       [](double rate) {
         SceneParts p;
         p.shading_rate = rate;
         p.camera = "Translate 0 0 3\n";
         p.patch = dome_patch();
         return scene_text(p);
       }},
      {"grazing",
       "angle above grazing (degrees)",
       "the patch turned until it is seen edge-on: 90 degrees faces the camera",
       {90, 30, 10, 1, 0.1, 0.01, 0.001},
       [](double above) {
         SceneParts p;
         p.camera = "Translate 0 0 3\n";
         p.object = "    Rotate " + g(90 - above) + " 1 0 0\n";
         p.patch = dome_patch(0.0);
         return scene_text(p);
       }},
      {"collapsed_edge",
       "length of the patch's first edge (fraction of its width)",
       "one edge of the patch shrunk to a point (a pole, as a sphere's or the teapot lid's): its "
       "normals there are ill-conditioned, then taken from near the edge",
       {1, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 0},
       [](double w) {
         SceneParts p;
         p.camera = "Translate 0 0 3\n";
         p.object = "    Rotate -30 1 0 0\n";
         p.patch = dome_patch(0.3, w);
         return scene_text(p);
       }},
      {"near_plane", "height of the eye above the surface (scene units)",
       "a floor from behind the eye to far in front of it (crossing the eye and near planes), "
       "the eye ever closer to it; near clip 1e-3",
       decades(-6, 0),
       [](double h) {
         SceneParts p;
         p.camera = "Rotate -20 1 0 0\n";  // look down at the floor a little
         p.object = "    Translate 0 " + g(-h) + " 2\n    Scale 4 1 6\n    Rotate 90 1 0 0\n";
         p.patch = dome_patch(0.0);
         return scene_text(p);
       }},
  };
  return families;
}

namespace {

struct RenderAttempt {
  bool ok = false;
  std::string message;
  FrameOutput frame;
};

RenderAttempt attempt(const ExtremeRenderer& render, const Scene& scene, Precision precision,
                      int threads) {
  RenderAttempt a;
  RenderSettings s;
  s.precision = precision;
  s.threads = threads;
  s.keep_stage_data = true;
  try {
    a.frame = render(scene, s);
    size_t bad = 0;
    for (float v : a.frame.image.data) bad += !std::isfinite(v);
    a.ok = bad == 0;
    if (!a.ok) a.message = std::to_string(bad) + " NaN/Inf values in the image";
  } catch (const std::exception& e) {
    a.message = e.what();
  }
  return a;
}

nlohmann::json attempt_json(const RenderAttempt& a) {
  nlohmann::json j;
  j["ok"] = a.ok;
  j["message"] = a.message;
  if (a.ok || !a.frame.image.data.empty()) {
    const RenderStats& s = a.frame.stats;
    j["leaves_diced"] = s.grids;
    j["micropolygons"] = s.micropolygons;
    j["splits"] = s.splits;
    j["eye_splits"] = s.eye_splits;
    j["eye_split_dropped"] = s.eye_split_dropped;
    j["samples_covered"] = s.samples_covered;
  }
  return j;
}

// Mean |float - double| over R G B of the pixels either render covers (alpha > 0).
double covered_mean_abs(const Image& a, const Image& b) {
  const int aa = a.channel_index("A"), ba = b.channel_index("A");
  double sum = 0;
  int64_t n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (!(a.at(x, y, aa) > 0 || b.at(x, y, ba) > 0)) continue;
      for (const char* c : {"R", "G", "B"})
        sum += std::fabs(double(a.at(x, y, a.channel_index(c))) - b.at(x, y, b.channel_index(c)));
      n += 3;
    }
  return n ? sum / double(n) : 0;
}

}  // namespace

nlohmann::json measure_extreme(const ExtremeFamily& family, double value, int threads,
                               const ExtremeRenderer& render) {
  nlohmann::json j;
  j["value"] = value;
  Scene scene;
  try {
    scene = parse_rib_string(family.scene_rib(value), family.name + "@" + short_num(value));
  } catch (const std::exception& e) {
    j["verdict"] = "scene_refused";
    j["acceptable"] = false;
    j["message"] = std::string("the generated scene was refused: ") + e.what();
    return j;
  }
  const RenderAttempt f = attempt(render, scene, Precision::kFloat, threads);
  const RenderAttempt d = attempt(render, scene, Precision::kDouble, threads);
  j["float"] = attempt_json(f);
  j["double"] = attempt_json(d);
  if (!d.ok) {
    j["verdict"] = f.ok ? "double_failed" : "both_failed";
    j["acceptable"] = false;
    j["message"] = "double: " + d.message + (f.ok ? "" : "; float: " + f.message);
    return j;
  }
  if (!f.ok) {
    j["verdict"] = "float_failed";
    j["acceptable"] = false;
    j["message"] = "float: " + f.message;
    return j;
  }
  DiffThresholds th;
  th.channels = {"R", "G", "B"};
  const DiffResult diff = compare(f.frame.image, d.frame.image, th);
  nlohmann::json e;
  e["mean_abs_error"] = diff.mean_abs_error;
  e["rmse"] = diff.rmse;
  e["max_abs_error"] = diff.max_abs_error;
  e["covered_mean_abs_error"] = covered_mean_abs(f.frame.image, d.frame.image);
  DumpDiffOptions model;
  model.scene = &scene;
  const DumpDiffResult dd = diff_dumps(f.frame.stages, d.frame.stages, model);
  e["leaves_only_float"] = dd.leaves.only_a;
  e["leaves_only_double"] = dd.leaves.only_b;
  e["leaf_outcome_mismatch"] = dd.leaves.outcome_mismatch;
  e["grid_max_p_relative"] = dd.grids.max_p_rel;
  e["grid_vertices_over_bound"] = dd.grids.p_over;
  e["samples_covered_float_only"] = dd.samples.coverage_a_only;
  e["samples_covered_double_only"] = dd.samples.coverage_b_only;
  e["samples_winner_differ"] = dd.samples.winner_differ;
  j["error"] = e;
  // Per stage, the float error against double beside the error model's bound.
  j["model"] = dump_diff_model_json(dd.model);
  const bool acceptable = diff.mean_abs_error <= kExtremeAcceptableMeanAbs;
  j["acceptable"] = acceptable;
  j["verdict"] = acceptable ? "ok" : "float_inaccurate";
  char b[160];
  std::snprintf(b, sizeof b, "float vs double mean abs error %.3g (acceptable <= %.3g)",
                diff.mean_abs_error, kExtremeAcceptableMeanAbs);
  std::string message = b;
  // Pieces both precisions drop are invisible to their comparison: say so.
  if (d.frame.stats.eye_split_dropped > 0)
    message += "; " + std::to_string(d.frame.stats.eye_split_dropped) +
               " pieces straddling the eye plane dropped at the eye-split limit (Option "
               "\"limits\" \"eyesplits\"), in double as in float";
  j["message"] = message;
  return j;
}

nlohmann::json run_extremes(const std::string& dir, int threads, const ExtremeRenderer& render,
                            const ExtremeProgress& progress, const std::string& command) {
  nlohmann::json report;
  report["command"] = command;
  report["acceptable_mean_abs_error"] = kExtremeAcceptableMeanAbs;
  report["families"] = nlohmann::json::array();
  for (const ExtremeFamily& f : extreme_families()) {
    nlohmann::json jf;
    jf["name"] = f.name;
    jf["parameter"] = f.parameter;
    jf["description"] = f.description;
    jf["points"] = nlohmann::json::array();
    jf["breakdown"] = nullptr;
    for (double v : f.values) {
      // The scene of every point, so any of them can be rendered again with `reyes render`.
      const std::filesystem::path rib =
          std::filesystem::path(dir) / "scenes" / (f.name + "-" + short_num(v) + ".rib");
      std::filesystem::create_directories(rib.parent_path());
      write_file_atomically(rib.string(), f.scene_rib(v));
      nlohmann::json p = measure_extreme(f, v, threads, render);
      p["scene"] = rib.string();
      if (progress)
        progress(f.name + " = " + short_num(v) + ": " + p.value("verdict", "") + ", " +
                 p.value("message", ""));
      if (jf["breakdown"].is_null() && !p.value("acceptable", false)) jf["breakdown"] = v;
      jf["points"].push_back(p);
    }
    report["families"].push_back(jf);
  }
  std::filesystem::create_directories(dir);
  write_file_atomically((std::filesystem::path(dir) / "extremes.json").string(),
                        report.dump(2) + "\n");
  write_file_atomically((std::filesystem::path(dir) / "extremes.html").string(),
                        extremes_report_html(report));
  return report;
}

}  // namespace reyes
