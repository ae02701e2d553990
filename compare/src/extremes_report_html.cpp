// extremes.html: one plot per family of the float-vs-double error against the extreme
// parameter (log axes), the acceptable bound as a line, the breakdown point marked, failed
// renders as crosses with their message; static SVG, no script, no network.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "reyes/compare/extremes.h"
#include "reyes/compare/report_files.h"

namespace reyes {

namespace {

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

constexpr double kErrorFloor = 1e-8;  // errors below (exact agreement) are drawn on the floor

std::string family_plot(const nlohmann::json& f, double bound) {
  const int W = 460, H = 280, L = 60, R = 14, T = 26, B = 42;
  // A value of 0 (a collapsed edge) is drawn one decade left of the smallest positive one.
  double x0 = 1e300, x1 = -1e300;
  bool zero = false;
  for (const auto& p : f["points"]) {
    const double v = p["value"].get<double>();
    if (!(v > 0)) {
      zero = true;
      continue;
    }
    x0 = std::min(x0, v), x1 = std::max(x1, v);
  }
  if (!(x0 <= x1)) x0 = x1 = 1;
  double lx0 = std::floor(std::log10(x0)) - (zero ? 1 : 0), lx1 = std::ceil(std::log10(x1));
  if (lx1 <= lx0) lx1 = lx0 + 1;
  const double ly0 = std::log10(kErrorFloor), ly1 = 0;  // 1e-8 .. 1
  const auto sx = [&](double v) {
    const double l = v > 0 ? std::log10(v) : lx0;
    return L + (l - lx0) / (lx1 - lx0) * (W - L - R);
  };
  const auto sy = [&](double e) {
    const double l = std::log10(std::max(e, kErrorFloor));
    return H - B - (std::min(l, ly1) - ly0) / (ly1 - ly0) * (H - T - B);
  };
  std::ostringstream s;
  s << "<svg class=\"plot\" id=\"extreme-" << html_escape(f["name"].get<std::string>())
    << "\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " " << H << "\">";
  s << "<text x=\"" << L << "\" y=\"16\" class=\"title\">"
    << html_escape(f["name"].get<std::string>()) << ": float vs double mean abs error</text>";
  for (double d = lx0; d <= lx1 + 1e-9; d += 1) {
    const double x = sx(std::pow(10, d));
    s << "<line class=\"grid\" x1=\"" << x << "\" x2=\"" << x << "\" y1=\"" << T << "\" y2=\""
      << H - B << "\"/><text x=\"" << x << "\" y=\"" << H - B + 14 << "\" text-anchor=\"middle\">"
      << (zero && d == lx0 ? std::string("0") : "1e" + std::to_string(int(d))) << "</text>";
  }
  for (double d = ly0; d <= ly1 + 1e-9; d += 2) {
    const double y = sy(std::pow(10, d));
    s << "<line class=\"grid\" x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << y << "\" y2=\""
      << y << "\"/><text x=\"" << L - 4 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">"
      << (d == ly0 ? "&lt;=1e" : "1e") << int(d) << "</text>";
  }
  s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 6 << "\" text-anchor=\"middle\">"
    << html_escape(f["parameter"].get<std::string>()) << " (log)</text>";
  s << "<line class=\"bound\" x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << sy(bound)
    << "\" y2=\"" << sy(bound) << "\"/><text class=\"boundlabel\" x=\"" << W - R - 2 << "\" y=\""
    << sy(bound) - 4 << "\" text-anchor=\"end\">acceptable &lt;= " << num(bound) << "</text>";
  if (!f["breakdown"].is_null()) {
    const double x = sx(f["breakdown"].get<double>());
    s << "<line class=\"breakdown\" x1=\"" << x << "\" x2=\"" << x << "\" y1=\"" << T << "\" y2=\""
      << H - B << "\"/><text class=\"breaklabel\" x=\"" << x + 3 << "\" y=\"" << T + 10
      << "\">breakdown " << num(f["breakdown"].get<double>()) << "</text>";
  }
  std::string path;
  for (const auto& p : f["points"]) {
    const double x = sx(p["value"].get<double>());
    if (!p.contains("error")) {
      const double y = T + 6;
      s << "<g class=\"failed\"><title>" << html_escape(p.value("message", ""))
        << "</title><path d=\"M" << x - 5 << " " << y - 5 << "L" << x + 5 << " " << y + 5 << "M"
        << x - 5 << " " << y + 5 << "L" << x + 5 << " " << y - 5 << "\"/></g>";
      continue;
    }
    const double e = p["error"]["mean_abs_error"].get<double>();
    path += (path.empty() ? "M" : "L") + num(x) + " " + num(sy(e));
    s << "<circle class=\"pt " << (p.value("acceptable", false) ? "ok" : "bad") << "\" cx=\"" << x
      << "\" cy=\"" << sy(e) << "\" r=\"4\"><title>" << num(p["value"].get<double>()) << ": "
      << html_escape(p.value("message", "")) << "</title></circle>";
  }
  if (!path.empty()) s << "<path class=\"series\" d=\"" << path << "\"/>";
  s << "</svg>";
  return s.str();
}

}  // namespace

std::string extremes_report_html(const nlohmann::json& r) {
  const double bound = r.value("acceptable_mean_abs_error", kExtremeAcceptableMeanAbs);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>reyes sweep "
       "--extremes</title><style>"
       "body{font:14px/1.4 system-ui,sans-serif;margin:24px;background:#fafafa;color:#222}"
       ".plots{display:flex;flex-wrap:wrap;gap:10px}.plot{background:#fff;border:1px solid #ddd}"
       ".plot text{font-size:11px}.plot .title{font-size:13px;font-weight:600}.grid{stroke:#eee}"
       ".bound{stroke:#ef8f00;stroke-dasharray:5 3}.breakdown{stroke:#c62828;stroke-width:2}"
       ".breaklabel{fill:#c62828}.series{fill:none;stroke:#1f77b4}.pt.ok{fill:#1f77b4}"
       ".pt.bad{fill:#c62828}.failed path{stroke:#c62828;stroke-width:2}"
       "table{border-collapse:collapse;font-size:12px;margin:6px 0}td,th{border:1px solid #ddd;"
       "padding:2px 6px;text-align:right}th{background:#f0f0f0}td.l{text-align:left}"
       "code{font-family:ui-monospace,monospace;font-size:12px}</style></head><body>\n";
  h << "<h1>Float against double at the extremes</h1><p>Acceptable: rendered, no NaN/Inf, mean "
       "abs error over R G B at most "
    << num(bound) << ". Reproduce: <code>" << html_escape(r.value("command", ""))
    << "</code></p>\n";
  h << "<div class=\"plots\">";
  for (const auto& f : r["families"]) h << family_plot(f, bound);
  h << "</div>\n";
  for (const auto& f : r["families"]) {
    h << "<h2>" << html_escape(f["name"].get<std::string>()) << "</h2><p>"
      << html_escape(f["description"].get<std::string>()) << ". Breakdown: "
      << (f["breakdown"].is_null() ? std::string("none in the range")
                                   : num(f["breakdown"].get<double>()))
      << "</p>\n<table><tr><th>" << html_escape(f["parameter"].get<std::string>())
      << "</th><th>verdict</th><th>mean abs</th><th>max abs</th><th>covered mean abs</th>"
         "<th>leaves only float / double</th><th>grid max rel P</th><th>coverage float-only / "
         "double-only</th><th>winners differ</th><th>message</th></tr>\n";
    for (const auto& p : f["points"]) {
      h << "<tr><td>" << num(p["value"].get<double>()) << "</td><td class=\"l\">"
        << html_escape(p.value("verdict", "")) << "</td>";
      if (p.contains("error")) {
        const auto& e = p["error"];
        h << "<td>" << num(e["mean_abs_error"].get<double>()) << "</td><td>"
          << num(e["max_abs_error"].get<double>()) << "</td><td>"
          << num(e["covered_mean_abs_error"].get<double>()) << "</td><td>"
          << e["leaves_only_float"].get<uint64_t>() << " / "
          << e["leaves_only_double"].get<uint64_t>() << "</td><td>"
          << num(e["grid_max_p_relative"].get<double>()) << "</td><td>"
          << e["samples_covered_float_only"].get<uint64_t>() << " / "
          << e["samples_covered_double_only"].get<uint64_t>() << "</td><td>"
          << e["samples_winner_differ"].get<uint64_t>() << "</td>";
      } else {
        h << "<td></td><td></td><td></td><td></td><td></td><td></td><td></td>";
      }
      h << "<td class=\"l\">" << html_escape(p.value("message", "")) << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  h << "</body></html>\n";
  return h.str();
}

}  // namespace reyes
