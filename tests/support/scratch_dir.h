// A scratch folder that belongs to one test: created with mkdtemp under <build>/test-tmp and
// named after the test, so tests that run at the same time (ctest -j, --repeat, two checkouts
// building side by side) never share, overwrite or delete each other's files. Removed when the
// test ends; with REYES_KEEP_SCRATCH=1 a failed test's folder is kept and named on stderr, so
// what it wrote can be looked at.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace reyes::test {

class ScratchDir {
 public:
  ScratchDir() {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name =
        info ? std::string(info->test_suite_name()) + "." + info->name() : std::string("scratch");
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_') c = '_';
    const std::filesystem::path root = std::filesystem::path(REYES_BINARY_DIR) / "test-tmp";
    std::filesystem::create_directories(root);
    std::string pattern = (root / (name + ".XXXXXX")).string();
    if (!mkdtemp(pattern.data()))
      throw std::runtime_error("cannot create a scratch folder from " + pattern);
    path_ = pattern;
  }
  ~ScratchDir() {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    if (info && info->result()->Failed()) {
      if (keep_requested()) {
        std::cerr << "[scratch] files of the failed test kept in " << path_.string() << "\n";
        return;
      }
      std::cerr << "[scratch] set REYES_KEEP_SCRATCH=1 to keep the failed test's files\n";
    }
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // The path of `name` inside the folder (not created).
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string str() const { return path_.string(); }

 private:
  // Kept only on request: failing renders' files filled build trees by gigabytes.
  static bool keep_requested() {
    const char* keep = std::getenv("REYES_KEEP_SCRATCH");
    return keep && *keep && std::string(keep) != "0";
  }
  std::filesystem::path path_;
};

}  // namespace reyes::test
