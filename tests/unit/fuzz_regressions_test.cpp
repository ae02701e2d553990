// Replays every input kept under tests/fuzz/regressions/<target>/ through the function its
// fuzzer drives (tests/fuzz/fuzz_targets.h): each is a finding that was fixed, or a
// hand-made input for a hole found while writing the targets (docs/reliability.md lists
// them). A regression crashes, reports under the sanitizers, or escapes as an exception that
// is not the documented error type, and fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "fuzz_targets.h"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> inputs(const std::string& target) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(REYES_FUZZ_REGRESSIONS_DIR) / target))
    if (e.is_regular_file() && e.path().filename() != "README.md") files.push_back(e.path());
  return files;
}

std::vector<uint8_t> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void replay(const std::string& target, void (*fn)(const uint8_t*, size_t)) {
  const std::vector<fs::path> files = inputs(target);
  ASSERT_FALSE(files.empty()) << "no regression inputs for " << target;
  for (const fs::path& p : files) {
    SCOPED_TRACE(p.string());
    const std::vector<uint8_t> b = bytes_of(p);
    EXPECT_NO_THROW(fn(b.data(), b.size()));
  }
}

TEST(FuzzRegressions, Rib) {
  replay("rib", reyes::fuzz::parse_rib_bytes);
}
TEST(FuzzRegressions, Dump) {
  replay("dump", reyes::fuzz::read_dump_bytes);
}
TEST(FuzzRegressions, Exr) {
  replay("exr", reyes::fuzz::read_exr_bytes);
}

}  // namespace
