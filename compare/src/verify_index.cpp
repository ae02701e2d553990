#include "reyes/compare/verify_index.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "reyes/compare/report_files.h"

namespace reyes {

namespace fs = std::filesystem;

std::vector<std::string> verify_scene_folders(const std::vector<std::string>& scenes) {
  std::vector<std::string> folders;
  std::map<std::string, int> seen;
  for (const std::string& s : scenes) {
    std::string stem = fs::path(s).stem().string();
    if (stem.empty()) stem = "scene";
    const int n = ++seen[stem];
    folders.push_back(n == 1 ? stem : stem + "-" + std::to_string(n));
  }
  return folders;
}

void write_verify_scene_list(const std::string& dir, const std::vector<std::string>& scenes) {
  fs::create_directories(dir);
  nlohmann::json j;
  j["scenes"] = scenes;
  j["folders"] = verify_scene_folders(scenes);
  write_file_atomically((fs::path(dir) / "scenes.json").string(), j.dump(2) + "\n");
}

std::vector<std::string> read_verify_scene_list(const std::string& dir) {
  std::ifstream in(fs::path(dir) / "scenes.json");
  if (!in) throw std::runtime_error(dir + "/scenes.json: no scene list here");
  try {
    return nlohmann::json::parse(in).at("scenes").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(dir + "/scenes.json: not a scene list: " + e.what());
  }
}

namespace {

int verdict_rank(const std::string& v) {
  if (v == "pass" || v == "skip") return 0;
  if (v == "warn") return 1;
  return 2;  // fail, missing
}

}  // namespace

nlohmann::json assemble_verify_index(const std::string& dir, const std::string& command) {
  const std::vector<std::string> scenes = read_verify_scene_list(dir);
  const std::vector<std::string> folders = verify_scene_folders(scenes);
  nlohmann::json index;
  index["command"] = command;
  index["scenes"] = nlohmann::json::array();
  int worst = 0;
  for (size_t i = 0; i < scenes.size(); ++i) {
    nlohmann::json s;
    s["scene"] = scenes[i];
    s["report"] = folders[i] + "/report.html";
    std::ifstream in(fs::path(dir) / folders[i] / "report.json");
    try {
      const nlohmann::json r = nlohmann::json::parse(in);
      s["verdict"] = r.at("verdict");
      int failed = 0, warned = 0;
      for (const auto& c : r.at("checks")) {
        failed += c.value("verdict", "") == "fail";
        warned += c.value("verdict", "") == "warn";
      }
      s["checks"] = r.at("checks").size();
      s["failed_checks"] = failed;
      s["warned_checks"] = warned;
    } catch (const std::exception&) {
      s["verdict"] = "missing";
      s["message"] =
          "no readable " + folders[i] + "/report.json (the scene's verify did not finish)";
    }
    worst = std::max(worst, verdict_rank(s["verdict"].get<std::string>()));
    index["scenes"].push_back(s);
  }
  index["exit_status"] = worst;
  index["verdict"] = worst == 0 ? "pass" : worst == 1 ? "warn" : "fail";
  write_file_atomically((fs::path(dir) / "index.json").string(), index.dump(2) + "\n");
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>reyes verify: "
    << scenes.size() << " scenes</title><style>body{font:14px/1.4 system-ui,sans-serif;margin:24px}"
    << "table{border-collapse:collapse}td,th{border:1px solid #ddd;padding:3px 8px;text-align:left}"
    << ".pass{color:#2e7d32}.warn{color:#ef8f00}.fail,.missing{color:#c62828;font-weight:600}"
    << "</style></head><body><h1>reyes verify: " << scenes.size() << " scenes, <span class=\""
    << index["verdict"].get<std::string>() << "\">" << index["verdict"].get<std::string>()
    << "</span></h1><p>Reproduce: <code>" << html_escape(command)
    << "</code></p><table><tr><th>scene"
    << "</th><th>verdict</th><th>checks (failed / warned)</th><th>report</th></tr>\n";
  for (const auto& s : index["scenes"]) {
    const std::string v = s["verdict"].get<std::string>();
    h << "<tr><td>" << html_escape(s["scene"].get<std::string>()) << "</td><td class=\"" << v
      << "\">" << v << "</td><td>";
    if (s.contains("checks"))
      h << s["checks"].get<int>() << " (" << s["failed_checks"].get<int>() << " / "
        << s["warned_checks"].get<int>() << ")";
    else
      h << html_escape(s.value("message", ""));
    h << "</td><td><a href=\"" << html_escape(s["report"].get<std::string>())
      << "\">report</a></td></tr>\n";
  }
  h << "</table></body></html>\n";
  write_file_atomically((fs::path(dir) / "index.html").string(), h.str());
  return index;
}

}  // namespace reyes
