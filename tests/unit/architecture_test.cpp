// The layer boundaries of docs/architecture.md, checked on the build itself so they cannot
// regress: the link graph CMake generated (build/architecture/<target>.links) and the include
// lines of the shared headers.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kLinks = fs::path(REYES_BINARY_DIR) / "architecture";
const fs::path kSource = fs::path(REYES_FIXTURES_DIR).parent_path();

bool have_target(const std::string& t) {
  return fs::exists(kLinks / (t + ".links"));
}

// Direct dependencies of a target: its ';'-separated list, with $<LINK_ONLY:x> unwrapped.
std::vector<std::string> direct_links(const std::string& target) {
  std::ifstream in(kLinks / (target + ".links"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ';')) {
    while (!item.empty() && (item.back() == '\n' || item.back() == ' ')) item.pop_back();
    const std::string prefix = "$<LINK_ONLY:";
    if (item.rfind(prefix, 0) == 0 && item.back() == '>')
      item = item.substr(prefix.size(), item.size() - prefix.size() - 1);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Everything a target links, directly or through the project's targets.
std::set<std::string> link_closure(const std::string& target) {
  std::set<std::string> seen;
  std::vector<std::string> todo = {target};
  while (!todo.empty()) {
    const std::string t = todo.back();
    todo.pop_back();
    if (!have_target(t)) continue;
    for (const std::string& d : direct_links(t))
      if (seen.insert(d).second) todo.push_back(d);
  }
  return seen;
}

TEST(Architecture, TheLinkGraphWasGenerated) {
  for (const char* t : {"reyes_core", "reyes_frame", "reyes_cpu", "reyes_compare", "reyes_cli"})
    EXPECT_TRUE(have_target(t)) << (kLinks / t).string();
}

TEST(Architecture, GpuLinksTheSharedLayerOnly) {
  if (!have_target("reyes_gpu")) GTEST_SKIP() << "the GPU backend is not built (no nvcc)";
  const std::set<std::string> links = link_closure("reyes_gpu");
  EXPECT_TRUE(links.count("reyes_frame"));
  for (const char* forbidden : {"reyes_cpu", "TBB::tbb", "reyes_io", "reyes_rib", "reyes_compare"})
    EXPECT_FALSE(links.count(forbidden)) << "reyes_gpu links " << forbidden;
}

TEST(Architecture, SharedLayersLinkNoRenderer) {
  for (const char* layer : {"reyes_core", "reyes_scene", "reyes_rib", "reyes_frame", "reyes_io"}) {
    const std::set<std::string> links = link_closure(layer);
    for (const char* forbidden : {"reyes_cpu", "reyes_gpu", "TBB::tbb", "reyes_backend"})
      EXPECT_FALSE(links.count(forbidden)) << layer << " links " << forbidden;
  }
  EXPECT_TRUE(link_closure("reyes_core").empty());
}

TEST(Architecture, VerificationLibraryDependsOnNoRendererOrCommandLine) {
  const std::set<std::string> links = link_closure("reyes_compare");
  for (const char* forbidden : {"reyes_cpu", "reyes_gpu", "reyes_backend", "reyes_cli"})
    EXPECT_FALSE(links.count(forbidden)) << "reyes_compare links " << forbidden;
}

// Each shared header includes only its own layer and the layers below it (by name).
TEST(Architecture, SharedHeadersIncludeOnlyLowerLayers) {
  const std::map<std::string, std::set<std::string>> allowed = {
      {"core", {"core"}},
      {"scene", {"core", "scene"}},
      {"frame", {"core", "scene", "frame"}},
      {"io", {"core", "scene", "frame", "io"}},
      {"cpu", {"core", "scene", "frame", "cpu"}},
  };
  const std::regex include_line(R"re(#include\s+"reyes/([a-z_]+)/)re");
  size_t headers = 0;
  for (const auto& [layer, ok] : allowed) {
    const fs::path dir = kSource / "reference" / layer / "include" / "reyes" / layer;
    ASSERT_TRUE(fs::is_directory(dir)) << dir;
    for (const auto& entry : fs::directory_iterator(dir)) {
      ++headers;
      std::ifstream in(entry.path());
      std::string line;
      int n = 0;
      while (std::getline(in, line)) {
        ++n;
        std::smatch m;
        if (!std::regex_search(line, m, include_line)) continue;
        EXPECT_TRUE(ok.count(m[1].str()))
            << entry.path().string() << ":" << n << " includes reyes/" << m[1] << "/";
      }
    }
  }
  EXPECT_GT(headers, 20u);
}

// CMake lists every source by name (a new file is a reviewed change): a file in a source
// folder that no CMakeLists.txt names would be silently left out, a test file never run.
TEST(Architecture, EverySourceFileIsListedInCMake) {
  const std::vector<std::pair<std::string, std::string>> folders = {
      {"compare/src", ".cpp"},
      {"compare/cli", ".cpp"},
      {"reference/scene/rib", ".cpp"},
      {"reference/frame/src", ".cpp"},
      {"reference/io/src", ".cpp"},
      {"reference/cpu/src", ".cpp"},
      {"gpu/src", ".cu"},
      {"gpu/src", ".cpp"},
      {"tests/unit", "_test.cpp"},
      {"tests/oracle", "_test.cpp"},
      {"tests/regression", "_test.cpp"},
      {"tests/gpu", "_test.cpp"},
  };
  size_t files = 0;
  for (const auto& [folder, suffix] : folders) {
    const fs::path dir = kSource / folder;
    fs::path owner = dir;  // the folder of the CMakeLists.txt nearest above
    while (!fs::exists(owner / "CMakeLists.txt")) owner = owner.parent_path();
    std::ifstream in(owner / "CMakeLists.txt");
    const std::string cmake((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (name.size() < suffix.size() ||
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
        continue;
      ++files;
      const std::string listed = fs::relative(entry.path(), owner).generic_string();
      // A whole word of the file: "    src/a.cpp" on its line, or "(reyes cli/main.cpp)".
      const std::regex word("[ (]" + std::regex_replace(listed, std::regex("[.]"), "[.]") +
                            "[\\n)]");
      EXPECT_TRUE(std::regex_search(cmake, word))
          << listed << " is not listed in " << (owner / "CMakeLists.txt").string();
    }
  }
  EXPECT_GT(files, 150u);
}

}  // namespace
