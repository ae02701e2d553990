// The sweep's outputs: which error metrics are plotted (and in which direction they improve),
// the Pareto fronts per metric and backend, points.csv and the self-contained report.html.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace reyes {

struct SweepMetric {
  const char* key;    // column in points.csv and report.json ("rmse")
  const char* label;  // axis title ("RMSE")
  bool lower_is_better;
  bool log_axis;  // plotted on a log axis (PSNR is already logarithmic)
};
// RMSE, PSNR, 1 - SSIM, mean abs error, RMSE in the silhouette band, RMSE in the interior.
const std::vector<SweepMetric>& sweep_metrics();

// The metric's value of a point entry of report.json (NaN when the point has none).
double sweep_metric_value(const nlohmann::json& point, const std::string& metric);

// Adds "pareto": {metric: true|false} to each point and returns {metric: {backend: [indices
// in increasing time]}} over the points with status "ok".
nlohmann::json mark_pareto_fronts(nlohmann::json& points);

std::string sweep_points_csv(const nlohmann::json& report);

// `images`: point key -> {"thumbnail": PNG bytes, "heatmap": PNG bytes}, embedded as data URIs.
using SweepImages = std::map<std::string, std::map<std::string, std::vector<unsigned char>>>;
std::string sweep_report_html(const nlohmann::json& report, const SweepImages& images);

}  // namespace reyes
