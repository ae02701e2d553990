// The verification report: a list of checks with verdicts, metrics and images, written as
// report.json (machines) and a self-contained report.html (people: inline CSS, images as
// base64 PNG data URIs, no network, no JavaScript). See docs/verification.md.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace reyes {

enum class Verdict : int { kPass = 0, kWarn = 1, kFail = 2, kSkip = -1 };
const char* verdict_label(Verdict v);  // "pass" | "warn" | "fail" | "skip"
Verdict worse(Verdict a, Verdict b);   // skip counts as pass

struct ReportImage {
  std::string label;
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // interleaved 8-bit RGB
};

struct ReportCheck {
  std::string name;  // e.g. "oracle (cpu)"
  std::string kind;  // render | oracle | dump_diff | image | drift | physical
  Verdict verdict = Verdict::kPass;
  std::string summary;                                       // one line
  std::vector<std::pair<std::string, std::string>> metrics;  // the table, in order
  std::vector<ReportImage> images;
  std::vector<std::string> commands;  // reproduce / regenerate
  std::string details;                // preformatted text (summary tables)
  nlohmann::json json;                // machine-readable details
};

struct Report {
  std::string title, scene, command;
  std::vector<ReportCheck> checks;
  Verdict verdict() const;
};

std::string base64_encode(const std::vector<unsigned char>& bytes);
std::vector<unsigned char> encode_png(const ReportImage& image);  // PNG file bytes

nlohmann::json report_to_json(const Report& report);
std::string report_to_html(const Report& report);                 // failures first
void write_report(const std::string& dir, const Report& report);  // report.json + report.html

}  // namespace reyes
