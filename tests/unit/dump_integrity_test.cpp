// The dump reader must refuse every dump that is not what a renderer wrote: a payload whose
// checksum no longer matches, a truncated file, bytes after the payload, a header that
// disagrees with info.json or with the other files, files of two renders mixed, and records
// inconsistent with each other. Each case names the file and what is wrong, and `reyes
// dump-diff` and `reyes oracle` exit with the bad-input code.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fixture_render.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/io/dump.h"
#include "scratch_dir.h"

namespace fs = std::filesystem;

namespace reyes {
namespace {

StageData render_sphere(uint32_t seed = 0) {
  return test::render_fixture("sphere", "32x32", 2, seed).stages;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}
void spit(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), std::streamsize(bytes.size()));
}

int run(const std::string& args) {
  const int rc = std::system((std::string(REYES_BIN) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// A good dump is read back as written; then each corruption of a copy of it must be refused
// with a message naming the file and containing `needle`.
class DumpIntegrity : public ::testing::Test {
 protected:
  void SetUp() override {
    good_ = render_sphere();
    write_dump(dir_.file("good"), good_, 4);
  }
  // Copies the good dump, corrupts it, expects read_dump and both commands to refuse it.
  void expect_refused(const std::string& what, const std::function<void(const fs::path&)>& corrupt,
                      const std::string& file, const std::string& needle) {
    SCOPED_TRACE(what);
    const fs::path d = dir_.path() / ("bad_" + std::to_string(++cases_));
    fs::copy(dir_.path() / "good", d);
    corrupt(d);
    try {
      read_dump(d.string());
      ADD_FAILURE() << "read without error";
    } catch (const DumpError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(file), std::string::npos) << msg;
      EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    }
    EXPECT_EQ(run("dump-diff " + d.string() + " " + dir_.file("good") + " -q"), kExitBadInput);
    EXPECT_EQ(run("oracle " + d.string() + " -q"), kExitBadInput);
  }
  test::ScratchDir dir_;
  StageData good_;
  int cases_ = 0;
};

const char* const kFiles[] = {"leaves.rdump", "grids.rdump", "shaded.rdump", "samples.rdump"};
constexpr size_t kHeader = 64;

TEST_F(DumpIntegrity, GoodDumpReadsBackAsWritten) {
  const StageData d = read_dump(dir_.file("good"));
  EXPECT_EQ(d.leaves.size(), good_.leaves.size());
  EXPECT_EQ(d.grids.size(), good_.grids.size());
  EXPECT_EQ(d.P, good_.P);
  EXPECT_EQ(d.Ci, good_.Ci);
  ASSERT_EQ(d.samples.size(), good_.samples.size());
  EXPECT_EQ(0, std::memcmp(d.samples.data(), good_.samples.data(),
                           d.samples.size() * sizeof(SampleDumpRecord)));
}

TEST_F(DumpIntegrity, ChecksumMismatchTruncationAndTrailingBytesAreRefused) {
  for (const char* f : kFiles) {
    const std::string name = f;
    expect_refused(
        name + ": one payload byte flipped",
        [&](const fs::path& d) {
          std::string b = slurp(d / name);
          b[kHeader + (b.size() - kHeader) / 2] ^= 0x10;
          spit(d / name, b);
        },
        name, "checksum mismatch");
    expect_refused(
        name + ": cut in the payload",
        [&](const fs::path& d) {
          const std::string b = slurp(d / name);
          spit(d / name, b.substr(0, kHeader + (b.size() - kHeader) / 2));
        },
        name, "truncated");
    expect_refused(
        name + ": cut in the header",
        [&](const fs::path& d) { spit(d / name, slurp(d / name).substr(0, 40)); }, name,
        "truncated");
    expect_refused(
        name + ": bytes appended",
        [&](const fs::path& d) { spit(d / name, slurp(d / name) + "extra"); }, name,
        // The sample file's size is known from info.json before it is read.
        name == "samples.rdump" ? "size does not match" : "truncated or padded");
    expect_refused(
        name + ": missing", [&](const fs::path& d) { fs::remove(d / name); }, name, "missing");
  }
}

// Header fields are outside the checksum: each must still be checked.
TEST_F(DumpIntegrity, HeaderFieldsAreChecked) {
  auto patch_header = [](const fs::path& file, size_t offset, uint64_t value, size_t bytes) {
    std::string b = slurp(file);
    std::memcpy(&b[offset], &value, bytes);
    spit(file, b);
  };
  expect_refused(
      "magic", [&](const fs::path& d) { patch_header(d / "grids.rdump", 0, 0x4b4e554a, 4); },
      "grids.rdump", "bad magic");
  expect_refused(
      "version", [&](const fs::path& d) { patch_header(d / "grids.rdump", 8, 7, 4); },
      "grids.rdump", "version 7");
  expect_refused(
      "stage", [&](const fs::path& d) { patch_header(d / "shaded.rdump", 12, 2, 4); },
      "shaded.rdump", "holds stage 2");
  expect_refused(
      "scalar size", [&](const fs::path& d) { patch_header(d / "shaded.rdump", 16, 8, 4); },
      "shaded.rdump", "scalar size");
  expect_refused(
      "reserved", [&](const fs::path& d) { patch_header(d / "leaves.rdump", 48, 1, 8); },
      "leaves.rdump", "reserved");
  expect_refused(
      "record count", [&](const fs::path& d) { patch_header(d / "samples.rdump", 24, 5, 8); },
      "samples.rdump", "info.json");
}

// Files of another render of the same scene (another seed: same sizes, other samples) are
// refused: info.json recorded each file's checksum.
TEST_F(DumpIntegrity, FilesOfAnotherRenderAreRefused) {
  write_dump(dir_.file("other"), render_sphere(7), 4);
  expect_refused(
      "samples of another seed",
      [&](const fs::path& d) {
        fs::copy_file(dir_.path() / "other" / "samples.rdump", d / "samples.rdump",
                      fs::copy_options::overwrite_existing);
      },
      "samples.rdump", "does not match info.json");
  // An edited info.json is caught by its own checksum; one edited consistently (the checksum
  // recomputed, as a broken writer would) by the precision its files hold.
  expect_refused(
      "info.json precision edited",
      [&](const fs::path& d) {
        nlohmann::json j = nlohmann::json::parse(slurp(d / "info.json"));
        j["precision"] = "double";
        spit(d / "info.json", j.dump());
      },
      "info.json", "checksum mismatch");
  expect_refused(
      "info.json precision rewritten",
      [&](const fs::path& d) {
        nlohmann::json j = nlohmann::json::parse(slurp(d / "info.json"));
        j["precision"] = "double";
        j.erase("info_checksum");
        const std::string text = j.dump();
        j["info_checksum"] = fnv1a64(text.data(), text.size());
        spit(d / "info.json", j.dump());
      },
      "leaves.rdump", "scalar size");
  expect_refused(
      "info.json gone", [&](const fs::path& d) { fs::remove(d / "info.json"); }, "info.json",
      "not a dump directory");
  expect_refused(
      "info.json not a dump's",
      [&](const fs::path& d) { spit(d / "info.json", "{\"format\": \"something else\"}"); },
      "info.json", "reyes-dump");
}

// Records consistent byte for byte (written by write_dump, checksums right) but not with each
// other, as a broken writer would leave them.
TEST_F(DumpIntegrity, InconsistentRecordsAreRefused) {
  auto rewrite = [&](const std::function<void(StageData&)>& mutate) {
    return [mutate](const fs::path& d) {
      StageData s = read_dump(d.string());
      mutate(s);
      write_dump(d.string(), s, 4);
    };
  };
  expect_refused("leaves out of order", rewrite([](StageData& s) {
                   std::swap(s.leaves[0], s.leaves[1]);
                   for (GridHeader& g : s.grids)
                     if (g.leaf_index < 2) g.leaf_index = 1 - g.leaf_index;
                 }),
                 "leaves.rdump", "canonical order");
  expect_refused("grid with another prim id",
                 rewrite([](StageData& s) { s.grids[1].prim_id += 1; }), "grids.rdump",
                 "prim id or dice rate");
  expect_refused("grid of a culled leaf", rewrite([](StageData& s) {
                   s.leaves[s.grids[0].leaf_index].outcome = uint8_t(LeafOutcome::kCulledFrustum);
                 }),
                 "grids.rdump", "not diced");
  expect_refused("diced leaf without a grid", rewrite([](StageData& s) {
                   for (LeafRecord& l : s.leaves)
                     if (l.outcome != uint8_t(LeafOutcome::kDiced)) {
                       l.outcome = uint8_t(LeafOutcome::kDiced);
                       l.nu = l.nv = 1;
                       return;
                     }
                   FAIL() << "no undiced leaf to turn";
                 }),
                 "grids.rdump", "has no grid");
  expect_refused("sample naming a grid that does not exist", rewrite([](StageData& s) {
                   for (SampleDumpRecord& r : s.samples)
                     if (r.key != kEmptyKey) {
                       r.grid = uint32_t(s.grids.size());
                       return;
                     }
                 }),
                 "samples.rdump", "does not have");
  expect_refused("empty sample naming a winner", rewrite([](StageData& s) {
                   for (SampleDumpRecord& r : s.samples)
                     if (r.key == kEmptyKey) {
                       r.grid = 0;
                       r.mp = 0;
                       return;
                     }
                 }),
                 "samples.rdump", "names a winner");
}

}  // namespace
}  // namespace reyes
