// Assembling a sweep: the point results in the report directory become report.json (with the
// Pareto fronts), points.csv and report.html.
#include "reyes/compare/sweep_report.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "reyes/compare/pareto.h"
#include "reyes/compare/report_files.h"
#include "reyes/compare/sweep.h"

namespace reyes {

namespace fs = std::filesystem;

const std::vector<SweepMetric>& sweep_metrics() {
  static const std::vector<SweepMetric> metrics = {
      {"rmse", "RMSE", true, true},
      {"psnr", "PSNR (dB)", false, false},
      {"dssim", "1 - SSIM", true, true},
      {"mean_abs_error", "mean abs error", true, true},
      {"rmse_band", "RMSE, silhouette band", true, true},
      {"rmse_interior", "RMSE, interior", true, true},
  };
  return metrics;
}

double sweep_metric_value(const nlohmann::json& p, const std::string& metric) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (p.value("status", "") != "ok" || !p.contains("error")) return nan;
  const nlohmann::json& e = p["error"];
  if (metric == "dssim") return 1.0 - e.at("ssim").get<double>();
  if (metric == "psnr")
    return e.at("psnr").is_null() ? std::numeric_limits<double>::infinity()
                                  : e.at("psnr").get<double>();
  return e.contains(metric) ? e.at(metric).get<double>() : nan;
}

nlohmann::json mark_pareto_fronts(nlohmann::json& points) {
  nlohmann::json fronts = nlohmann::json::object();
  std::vector<std::string> backends;
  for (const auto& p : points) {
    const std::string b = p.value("backend", "");
    if (std::find(backends.begin(), backends.end(), b) == backends.end()) backends.push_back(b);
  }
  for (auto& p : points) p["pareto"] = nlohmann::json::object();
  for (const SweepMetric& m : sweep_metrics()) {
    for (auto& p : points) p["pareto"][m.key] = false;
    for (const std::string& b : backends) {
      std::vector<TradePoint> trade;
      std::vector<size_t> index;
      for (size_t i = 0; i < points.size(); ++i) {
        if (points[i].value("backend", "") != b || points[i].value("status", "") != "ok") continue;
        trade.push_back(
            {points[i].at("median_ms").get<double>(), sweep_metric_value(points[i], m.key)});
        index.push_back(i);
      }
      nlohmann::json list = nlohmann::json::array();
      for (size_t k : pareto_front(trade, m.lower_is_better)) {
        list.push_back(index[k]);
        points[index[k]]["pareto"][m.key] = true;
      }
      fronts[m.key][b] = list;
    }
  }
  return fronts;
}

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

std::string csv_number(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

std::string sweep_points_csv(const nlohmann::json& report) {
  std::ostringstream o;
  std::vector<std::string> axes;
  for (const auto& a : report.at("plan").at("axes"))
    axes.push_back(a.at("name").get<std::string>());
  o << "index,label,backend";
  for (const std::string& a : axes) o << "," << a;
  o << ",status,median_ms,frames,micropolygons,grids,samples_tested,samples_total,"
       "samples_covered,samples_hit,sample_test_efficiency,peak_rss_mib";
  const char* error_columns[] = {"rmse",
                                 "psnr",
                                 "ssim",
                                 "mean_abs_error",
                                 "max_abs_error",
                                 "rmse_band",
                                 "rmse_interior",
                                 "mae_band",
                                 "mae_interior",
                                 "band_pixels",
                                 "interior_pixels",
                                 "see_through_pixels",
                                 "error_corr_lag1",
                                 "error_corr_peak",
                                 "error_corr_peak_lag"};
  for (const char* c : error_columns) o << "," << c;
  for (const SweepMetric& m : sweep_metrics()) o << ",pareto_" << m.key;
  o << ",message\n";
  const auto& points = report.at("points");
  for (size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const bool ok = p.value("status", "") == "ok";
    o << i << "," << csv_field(p.value("label", "")) << "," << p.value("backend", "");
    for (const std::string& a : axes)
      o << ","
        << csv_field(p.contains("values") && p["values"].contains(a)
                         ? p["values"][a].get<std::string>()
                         : "");
    o << "," << p.value("status", "");
    if (ok) {
      o << "," << csv_number(p.at("median_ms").get<double>()) << "," << p.at("frame_ms").size()
        << "," << p.at("micropolygons").get<uint64_t>() << "," << p.at("grids").get<uint64_t>()
        << "," << p.at("samples_tested").get<uint64_t>() << ","
        << p.at("samples_total").get<uint64_t>() << "," << p.at("samples_covered").get<uint64_t>()
        << "," << p.at("samples_hit").get<uint64_t>() << ","
        << csv_number(p.at("samples_tested").get<uint64_t>()
                          ? double(p.at("samples_hit").get<uint64_t>()) /
                                double(p.at("samples_tested").get<uint64_t>())
                          : std::nan(""))
        << "," << csv_number(double(p.at("peak_rss_bytes").get<uint64_t>()) / (1 << 20));
      const auto& e = p.at("error");
      for (const char* c : error_columns)
        o << "," << (e.at(c).is_null() ? std::string("inf") : csv_number(e.at(c).get<double>()));
      for (const SweepMetric& m : sweep_metrics())
        o << "," << (p.at("pareto").value(m.key, false) ? "1" : "0");
    } else {
      o << std::string(10 + std::size(error_columns) + sweep_metrics().size(), ',');
    }
    o << "," << csv_field(p.value("message", "")) << "\n";
  }
  return o.str();
}

namespace {

std::vector<unsigned char> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<unsigned char>((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
}

}  // namespace

nlohmann::json assemble_sweep_report(const std::string& dir) {
  const SweepPlan plan = read_plan(dir);
  nlohmann::json report;
  report["command"] = plan.command;
  report["plan"] = plan_to_json(plan);
  report["plan"].erase("points");
  report["reference"] = plan.reference_file.empty() ? "rendered: " + reference_settings_text()
                                                    : "file: " + plan.reference_file;
  report["heatmap_scale"] = kSweepHeatmapScale;
  nlohmann::json points = nlohmann::json::array();
  SweepImages images;
  for (const SweepPoint& pt : plan.points) {
    const std::string key = point_key(plan, pt);
    const fs::path stem = fs::path(dir) / "points" / key;
    nlohmann::json j;
    std::ifstream in(stem.string() + ".json");
    try {
      if (in) j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception&) {
      j = nullptr;
    }
    if (!j.is_object() || j.value("key", "") != key) {
      SweepPointResult missing;
      missing.point = pt;
      missing.key = key;
      missing.status = "missing";
      missing.message = "no result in " + stem.string() + ".json (the point did not run)";
      j = point_to_json(missing);
    }
    if (j.value("status", "") == "ok") {
      images[key]["thumbnail"] = read_bytes(stem.string() + ".png");
      images[key]["heatmap"] = read_bytes(stem.string() + ".heat.png");
    }
    points.push_back(j);
  }
  report["fronts"] = mark_pareto_fronts(points);
  report["points"] = points;
  nlohmann::json counts = nlohmann::json::object();
  for (const auto& p : points)
    counts[p.value("status", "?")] = counts.value(p.value("status", "?"), 0) + 1;
  report["counts"] = counts;
  report["metrics"] = nlohmann::json::array();
  for (const SweepMetric& m : sweep_metrics())
    report["metrics"].push_back({{"key", m.key},
                                 {"label", m.label},
                                 {"lower_is_better", m.lower_is_better},
                                 {"log_axis", m.log_axis}});
  write_file_atomically((fs::path(dir) / "report.json").string(), report.dump(2) + "\n");
  write_file_atomically((fs::path(dir) / "points.csv").string(), sweep_points_csv(report));
  write_file_atomically((fs::path(dir) / "report.html").string(),
                        sweep_report_html(report, images));
  return report;
}

}  // namespace reyes
