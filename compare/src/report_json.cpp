// Verdict arithmetic and report.json.
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "reyes/compare/report.h"

namespace reyes {

const char* verdict_label(Verdict v) {
  switch (v) {
    case Verdict::kPass:
      return "pass";
    case Verdict::kWarn:
      return "warn";
    case Verdict::kFail:
      return "fail";
    default:
      return "skip";
  }
}

Verdict worse(Verdict a, Verdict b) {
  const int x = a == Verdict::kSkip ? 0 : int(a), y = b == Verdict::kSkip ? 0 : int(b);
  return Verdict(x > y ? x : y);
}

Verdict Report::verdict() const {
  Verdict v = Verdict::kPass;
  for (const ReportCheck& c : checks) v = worse(v, c.verdict);
  return v;
}

nlohmann::json report_to_json(const Report& r) {
  nlohmann::json j;
  j["title"] = r.title;
  j["scene"] = r.scene;
  j["command"] = r.command;
  j["verdict"] = verdict_label(r.verdict());
  j["exit_status"] = int(r.verdict());
  nlohmann::json checks = nlohmann::json::array();
  for (const ReportCheck& c : r.checks) {
    nlohmann::json m = nlohmann::json::object();
    for (const auto& [k, v] : c.metrics) m[k] = v;
    nlohmann::json images = nlohmann::json::array();
    for (const ReportImage& im : c.images) images.push_back(im.label);
    checks.push_back({{"name", c.name},
                      {"kind", c.kind},
                      {"verdict", verdict_label(c.verdict)},
                      {"summary", c.summary},
                      {"metrics", m},
                      {"images", images},
                      {"commands", c.commands},
                      {"details", c.json}});
  }
  j["checks"] = checks;
  return j;
}

void write_report(const std::string& dir, const Report& r) {
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(std::filesystem::path(dir) / "report.json");
    out << report_to_json(r).dump(2) << "\n";
    if (!out) throw std::runtime_error(dir + "/report.json: cannot write");
  }
  std::ofstream out(std::filesystem::path(dir) / "report.html");
  out << report_to_html(r);
  if (!out) throw std::runtime_error(dir + "/report.html: cannot write");
}

}  // namespace reyes
