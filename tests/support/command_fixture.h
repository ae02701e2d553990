// A test that runs the `reyes` command line as a user does: a scratch directory per test,
// the command's exit status, and what it printed.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace reyes::test {

class CommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // The process id too: two test binaries running at once (the GPU suite of two builds, the
    // planted faults beside it) must not share, and remove, each other's scratch directory.
    dir_ = std::filesystem::temp_directory_path() /
           ("reyes_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
            std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  // Runs `reyes ARGS` with stdout in out.txt and stderr in err.txt; its exit status.
  int reyes(const std::string& args) {
    const std::string cmd =
        std::string(REYES_BIN) + " " + args + " > " + path("out.txt") + " 2> " + path("err.txt");
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  std::string read(const std::string& name) const {
    std::ifstream in(dir_ / name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::string err() const { return read("err.txt"); }
  std::string out() const { return read("out.txt"); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string fixture(const std::string& name) {
    return std::string(REYES_FIXTURES_DIR) + "/" + name;
  }
  std::filesystem::path dir_;
};

}  // namespace reyes::test
