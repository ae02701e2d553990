// Option requests (camera, image, sampling, limits): only before WorldBegin.
#include <cmath>

#include "parser_state.h"

namespace reyes::rib {

namespace {

void require_positive(const Request& r, double x, const char* what) {
  if (!(x > 0)) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%g", x);
    fail_at(r, std::string(what) + " must be positive, got " + buf);
  }
}

void format(Parser& p, const Request& r) {
  ArgReader a(r);
  int xres = a.integer("xresolution");
  int yres = a.integer("yresolution");
  double aspect = a.number("pixelaspectratio");
  a.finish();
  if (xres <= 0 || yres <= 0)
    fail_at(r, "the resolution must be positive, got " + std::to_string(xres) + " x " +
                   std::to_string(yres));
  require_positive(r, aspect, "the pixel aspect ratio");
  if (!p.options_allowed(r)) return;
  p.scene.options.xres = xres;
  p.scene.options.yres = yres;
  p.scene.options.pixel_aspect = static_cast<float>(aspect);
}

void frame_aspect_ratio(Parser& p, const Request& r) {
  ArgReader a(r);
  double aspect = a.number("frameaspectratio");
  a.finish();
  require_positive(r, aspect, "the frame aspect ratio");
  if (!p.options_allowed(r)) return;
  p.scene.options.frame_aspect = static_cast<float>(aspect);
}

void screen_window(Parser& p, const Request& r) {
  ArgReader a(r);
  std::vector<double> w = a.numbers(4, "left right bottom top");
  a.finish();
  if (!(w[0] != w[1]) || !(w[2] != w[3]))
    fail_at(r, "the screen window is empty (left == right or bottom == top)");
  if (!p.options_allowed(r)) return;
  p.scene.options.screen_window_set = true;
  for (int i = 0; i < 4; ++i) p.scene.options.screen_window[i] = w[i];
}

void clipping(Parser& p, const Request& r) {
  ArgReader a(r);
  double near = a.number("near"), far = a.number("far");
  a.finish();
  require_positive(r, near, "the near clipping distance");
  if (!(far > near)) fail_at(r, "the far clipping distance must be greater than the near one");
  if (!p.options_allowed(r)) return;
  p.scene.options.near_clip = near;
  p.scene.options.far_clip = far;
}

void projection(Parser& p, const Request& r) {
  ArgReader a(r);
  std::string name = a.string("projection name");
  std::vector<Param> params = a.params();
  if (!p.options_allowed(r)) return;
  RenderOptions& o = p.scene.options;
  if (name == "perspective") {
    o.projection = Projection::kPerspective;
    o.fov = 90;
    p.check_params(r, params, {"fov"});
    for (const Param& prm : params) {
      if (prm.name != "fov") continue;
      double fov = param_number(r, prm);
      if (!(fov > 0 && fov < 180)) fail_at(r, prm.value, "\"fov\" must be in (0, 180) degrees");
      o.fov = static_cast<float>(fov);
    }
  } else if (name == "orthographic") {
    o.projection = Projection::kOrthographic;
    p.check_params(r, params, {});
  } else {
    p.warn(r, "unknown projection '" + name + "': using orthographic");
    o.projection = Projection::kOrthographic;
  }
  // Projection marks the camera coordinate system: transforms given before it would be
  // screen-space transforms, which this subset does not support.
  if (p.ctm.moving() || p.ctm.keys[0] != glm::dmat4(1.0))
    p.warn(r,
           "transforms before Projection (screen-space transforms) are not supported; "
           "they are discarded");
  p.ctm = MovingMatrix{};
}

void pixel_samples(Parser& p, const Request& r) {
  ArgReader a(r);
  double x = a.number("xsamples"), y = a.number("ysamples");
  a.finish();
  require_positive(r, x, "PixelSamples x");
  require_positive(r, y, "PixelSamples y");
  if (x > 65536 || y > 65536) fail_at(r, "PixelSamples larger than 65536 per axis");
  if (!p.options_allowed(r)) return;
  int xi = std::max(1, static_cast<int>(std::lround(x)));
  int yi = std::max(1, static_cast<int>(std::lround(y)));
  if (xi != x || yi != y)
    p.warn(r, "PixelSamples rounded to " + std::to_string(xi) + " " + std::to_string(yi));
  p.scene.options.pixel_samples_x = xi;
  p.scene.options.pixel_samples_y = yi;
}

void shading_rate(Parser& p, const Request& r) {
  ArgReader a(r);
  double rate = a.number("shading rate");
  a.finish();
  require_positive(r, rate, "ShadingRate");
  // ShadingRate is an attribute in RenderMan; here there is one rate for the frame. Inside the
  // world it is taken while no primitive has been read yet.
  if (p.in_world && !p.scene.primitives.empty()) {
    if (static_cast<float>(rate) != p.scene.options.shading_rate)
      p.warn_once(r, "late ShadingRate",
                  "per-primitive shading rates are not supported; the frame keeps ShadingRate " +
                      std::to_string(p.scene.options.shading_rate));
    return;
  }
  if (p.ignore_world) return;
  p.scene.options.shading_rate = static_cast<float>(rate);
}

void pixel_filter(Parser& p, const Request& r) {
  ArgReader a(r);
  std::string name = a.string("filter name");
  double xw = a.number("xwidth"), yw = a.number("ywidth");
  a.finish();
  require_positive(r, xw, "the filter x width");
  require_positive(r, yw, "the filter y width");
  if (!p.options_allowed(r)) return;
  PixelFilter& f = p.scene.options.filter;
  f.xwidth = static_cast<float>(xw);
  f.ywidth = static_cast<float>(yw);
  if (name == "box") {
    f.type = FilterType::kBox;
  } else if (name == "triangle") {
    f.type = FilterType::kTriangle;
  } else if (name == "gaussian") {
    f.type = FilterType::kGaussian;
  } else if (name == "catmull-rom" || name == "catmullrom") {
    f.type = FilterType::kCatmullRom;
  } else {
    p.warn(r, "unsupported pixel filter '" + name + "': using gaussian 2 2");
    f = PixelFilter();
  }
}

void exposure(Parser& p, const Request& r) {
  ArgReader a(r);
  double gain = a.number("gain"), gamma = a.number("gamma");
  a.finish();
  require_positive(r, gamma, "the exposure gamma");
  if (gain < 0) fail_at(r, "the exposure gain must not be negative");
  if (!p.options_allowed(r)) return;
  p.scene.options.exposure_gain = static_cast<float>(gain);
  p.scene.options.exposure_gamma = static_cast<float>(gamma);
}

void display(Parser& p, const Request& r) {
  ArgReader a(r);
  std::string name = a.string("display name");
  std::string type = a.string("display type");
  std::string mode = a.string("display mode");
  std::vector<Param> params = a.params();
  if (!p.options_allowed(r)) return;
  if (!name.empty() && name[0] == '+') {
    p.warn_once(r, "extra display",
                "only one display is supported; additional display '" + name + "' ignored");
    return;
  }
  p.check_params(r, params, {});
  p.scene.options.display_name = name;
  p.scene.options.display_type = type;
  p.scene.options.display_mode = mode;
}

void hider(Parser& p, const Request& r) {
  ArgReader a(r);
  std::string name = a.string("hider name");
  std::vector<Param> params = a.params();
  if (!p.options_allowed(r)) return;
  if (name != "hidden") {
    p.warn(r, "unsupported hider '" + name + "': using \"hidden\"");
    return;
  }
  p.check_params(r, params, {"jitter"});
  for (const Param& prm : params)
    if (prm.name == "jitter") p.scene.options.jitter = param_number(r, prm) != 0;
}

void option(Parser& p, const Request& r) {
  ArgReader a(r);
  std::string name = a.string("option name");
  std::vector<Param> params = a.params();
  if (!p.options_allowed(r)) return;
  if (name == "dice") {
    p.check_params(r, params, {"watertight"});
    for (const Param& prm : params) {
      const double x = param_number(r, prm);
      if (x != 0 && x != 1) fail_at(r, prm.value, "\"watertight\" must be 0 or 1");
      p.scene.options.crack_free_dicing = x != 0;
    }
    return;
  }
  if (name != "limits") {
    p.warn_once(r, "option " + name, "unsupported Option \"" + name + "\" ignored");
    return;
  }
  p.check_params(r, params, {"gridsize", "eyesplits", "bucketsize"});
  RenderOptions& o = p.scene.options;
  auto positive_int = [&](const Param& prm, double x) {
    if (!(x >= 1) || x != std::floor(x) || x > 1e9)
      fail_at(r, prm.value, "\"" + prm.name + "\" must be a positive integer");
    return static_cast<int>(x);
  };
  for (const Param& prm : params) {
    if (prm.name == "gridsize") o.grid_size = positive_int(prm, param_number(r, prm));
    if (prm.name == "eyesplits") {
      double x = param_number(r, prm);
      if (!(x >= 0) || x != std::floor(x) || x > 1e9)
        fail_at(r, prm.value, "\"eyesplits\" must be a non-negative integer");
      o.eye_splits = static_cast<int>(x);
    }
    if (prm.name == "bucketsize") {
      std::vector<double> b = param_numbers(r, prm, 2);
      o.bucket_size[0] = positive_int(prm, b[0]);
      o.bucket_size[1] = positive_int(prm, b[1]);
    }
  }
}

}  // namespace

void add_option_handlers(HandlerTable& t) {
  t["Format"] = format;
  t["FrameAspectRatio"] = frame_aspect_ratio;
  t["ScreenWindow"] = screen_window;
  t["Clipping"] = clipping;
  t["Projection"] = projection;
  t["PixelSamples"] = pixel_samples;
  t["ShadingRate"] = shading_rate;
  t["PixelFilter"] = pixel_filter;
  t["Exposure"] = exposure;
  t["Display"] = display;
  t["Hider"] = hider;
  t["Option"] = option;
}

}  // namespace reyes::rib
