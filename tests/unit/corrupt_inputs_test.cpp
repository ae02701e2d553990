// Corrupt inputs to the verifier: every truncation, bit flip and version change of a dump or an
// EXR is either a clear error (exit 65/66) or harmless (the data read back is the data
// written) — never a crash and never a different result passed off as the real one. And a
// render killed while writing its dump never leaves a directory that reads as complete.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "reyes/compare/exit_codes.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/io/dump.h"
#include "reyes/io/image_io.h"
#include "test_scenes.h"

namespace fs = std::filesystem;

namespace reyes {
namespace {

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("reyes_corrupt_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

StageData rendered_stage_data(int size, uint32_t seed, double shift = 0) {
  Scene scene = test::orthographic_raster_scene(size, size, 2);
  Primitive prim;
  prim.material = 1;
  prim.patch = test::flat_patch(1.3 + shift, 2.1, size - 2.7 + shift, size - 1.2, 5.0);
  scene.primitives.push_back(prim);
  RenderSettings s;
  s.keep_stage_data = true;
  s.seed = seed;
  return render_cpu(scene, s).stages;
}

template <typename V>
bool same_bytes(const std::vector<V>& a, const std::vector<V>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(V)) == 0;
}

bool same_info(const FrameInfo& a, const FrameInfo& b) {
  const SamplerParams &x = a.sampler, &y = b.sampler;
  const CameraT<double>&c = a.camera, &d = b.camera;
  return a.backend == b.backend && a.precision == b.precision && a.scene == b.scene &&
         a.width == b.width && a.height == b.height && x.strata_x == y.strata_x &&
         x.strata_y == y.strata_y && x.seed == y.seed && x.jitter == y.jitter &&
         x.time_lens == y.time_lens && x.repeat_tile == y.repeat_tile &&
         a.rasterizer == b.rasterizer && c.xres == d.xres && c.yres == d.yres &&
         c.projection == d.projection && c.inv_tan_half_fov == d.inv_tan_half_fov &&
         c.screen_left == d.screen_left && c.screen_right == d.screen_right &&
         c.screen_bottom == d.screen_bottom && c.screen_top == d.screen_top &&
         c.near_clip == d.near_clip && c.far_clip == d.far_clip &&
         a.shading_rate == b.shading_rate && a.grid_size == b.grid_size &&
         a.eye_split_limit == b.eye_split_limit;
}

bool same_dump(const StageData& a, const StageData& b) {
  return same_info(a.info, b.info) && same_bytes(a.leaves, b.leaves) &&
         same_bytes(a.grids, b.grids) && a.P == b.P && a.N == b.N && a.u == b.u && a.v == b.v &&
         a.Ci == b.Ci && a.Oi == b.Oi && same_bytes(a.samples, b.samples);
}

const char* const kDumpFiles[] = {"info.json", "leaves.rdump", "grids.rdump", "shaded.rdump",
                                  "samples.rdump"};

// Reads `dir`: a DumpError (the clear error) or exactly `original` (a harmless change).
::testing::AssertionResult error_or_same(const fs::path& dir, const StageData& original) {
  try {
    const StageData d = read_dump(dir.string());
    if (same_dump(d, original)) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "read a different dump without an error";
  } catch (const DumpError&) {
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "not a DumpError: " << e.what();
  }
}

class CorruptDump : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch("dump");
    original_ = rendered_stage_data(12, 1);
    write_dump((dir_ / "good").string(), original_, 4);
    ASSERT_TRUE(same_dump(read_dump((dir_ / "good").string()), original_));
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A fresh copy of the good dump with `file` replaced by `bytes`.
  fs::path variant(const std::string& file, const std::string& bytes) {
    const fs::path v = dir_ / "variant";
    fs::remove_all(v);
    fs::copy(dir_ / "good", v);
    spit(v / file, bytes);
    return v;
  }
  fs::path dir_;
  StageData original_;
};

TEST_F(CorruptDump, EveryTruncationIsAnError) {
  for (const char* file : kDumpFiles) {
    const std::string bytes = slurp(dir_ / "good" / file);
    for (size_t keep :
         {size_t(0), size_t(1), size_t(63), size_t(64), bytes.size() / 2, bytes.size() - 1}) {
      if (keep >= bytes.size()) continue;
      const fs::path v = variant(file, bytes.substr(0, keep));
      if (std::string(file) == "info.json")  // its last byte is a newline: harmless to lose
        EXPECT_TRUE(error_or_same(v, original_)) << "info.json cut to " << keep;
      else
        EXPECT_THROW(read_dump(v.string()), DumpError)
            << file << " cut to " << keep << " of " << bytes.size();
    }
  }
}

TEST_F(CorruptDump, EveryBitFlipIsAnErrorOrHarmless) {
  size_t flips = 0, errors = 0;
  for (const char* file : kDumpFiles) {
    const std::string bytes = slurp(dir_ / "good" / file);
    // Every byte of the headers, a stride through info.json and the payloads (primes, so every
    // bit position and field offset is hit).
    const size_t stride = std::string(file) == "info.json" ? 3 : 37;
    for (size_t pos = 0; pos < bytes.size(); pos += pos < 64 ? 1 : stride) {
      std::string flipped = bytes;
      flipped[pos] = char(flipped[pos] ^ (1 << (pos % 8)));
      const fs::path v = variant(file, flipped);
      ASSERT_TRUE(error_or_same(v, original_)) << file << " byte " << pos;
      ++flips;
      try {
        read_dump(v.string());
      } catch (const DumpError&) {
        ++errors;
      }
    }
  }
  // Harmless flips exist only in info.json's layout (whitespace that stays whitespace).
  EXPECT_GT(errors, flips * 95 / 100) << errors << " errors in " << flips << " flips";
}

TEST_F(CorruptDump, VersionMismatchNamesBothVersions) {
  std::string leaves = slurp(dir_ / "good" / "leaves.rdump");
  leaves[8] = char(kDumpVersion + 1);  // u32 version at offset 8
  try {
    read_dump(variant("leaves.rdump", leaves).string());
    FAIL();
  } catch (const DumpError& e) {
    EXPECT_NE(
        std::string(e.what()).find("dump version " + std::to_string(kDumpVersion + 1) +
                                   ", this build reads version " + std::to_string(kDumpVersion)),
        std::string::npos)
        << e.what();
  }
  std::string info = slurp(dir_ / "good" / "info.json");
  const std::string version = "\"version\": " + std::to_string(kDumpVersion);
  const size_t at = info.find(version);
  ASSERT_NE(at, std::string::npos);
  info.replace(at, version.size(), "\"version\": 7");
  try {
    read_dump(variant("info.json", info).string());
    FAIL();
  } catch (const DumpError& e) {
    EXPECT_NE(std::string(e.what()).find("dump version 7"), std::string::npos) << e.what();
  }
}

TEST_F(CorruptDump, AForeignInfoIsRefusedBeforeAllocatingItsSamples) {
  // A well-formed info.json (its checksum right) that claims 10^9 x 12 pixels over the good
  // 12 x 12 x 4 spp sample file: refused from the file size, without a 1.5 TB allocation.
  StageData foreign = original_;
  foreign.info.width = 1000000000;
  write_dump((dir_ / "foreign").string(), foreign, 4);
  try {
    read_dump((dir_ / "foreign").string());
    FAIL();
  } catch (const DumpError& e) {
    EXPECT_NE(std::string(e.what()).find("size does not match the 48000000000 samples"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(CorruptDump, TheCommandsAnswer65ForCorruptAnd66ForMissing) {
  const std::string bin = REYES_BIN;
  std::string samples = slurp(dir_ / "good" / "samples.rdump");
  const fs::path v = variant("samples.rdump", samples.substr(0, samples.size() / 2));
  auto run = [&](const std::string& args) {
    const int rc = std::system((bin + " " + args + " > /dev/null 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  EXPECT_EQ(run("dump-diff " + (dir_ / "good").string() + " " + v.string()), kExitBadInput);
  EXPECT_EQ(run("oracle " + v.string()), kExitBadInput);
  EXPECT_EQ(run("dump-diff " + (dir_ / "good").string() + " " + (dir_ / "absent").string()),
            kExitNoInput);
  fs::remove(v / "info.json");
  EXPECT_EQ(run("oracle " + v.string()), kExitBadInput);  // a directory, but not a complete dump
}

TEST(KilledDump, NeverReadsAsComplete) {
  // A child rewrites the same directory with two different dumps in turn; it is killed at a
  // random moment. Whatever is left must read as one of the two, or as an error. The two have
  // the same structure (counts, dice rates) and different contents (vertices shifted by a
  // hundredth of a pixel, another seed), so a mix of their files would read without a
  // structural error: only the completeness rules stop it.
  const fs::path dir = scratch("killed");
  const StageData a = rendered_stage_data(96, 1), b = rendered_stage_data(96, 2, 0.01);
  ASSERT_FALSE(same_bytes(a.samples, b.samples));
  ASSERT_NE(a.P, b.P);
  ASSERT_TRUE(same_bytes(a.grids, b.grids)) << "the same structure";
  std::mt19937 rng(12345);
  int complete = 0, incomplete = 0;
  for (int round = 0; round < 40; ++round) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 0;; ++i) write_dump((dir / "d").string(), i % 2 ? b : a, 4);
    }
    ::usleep(useconds_t(2000 + rng() % 30000));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    try {
      const StageData d = read_dump((dir / "d").string());
      ASSERT_TRUE(same_dump(d, a) || same_dump(d, b)) << "round " << round << ": a mixed dump";
      ++complete;
    } catch (const DumpError&) {
      ++incomplete;
    }
  }
  EXPECT_GT(incomplete, 0) << "no kill landed inside a write: the test proved nothing";
  fs::remove_all(dir);
}

class CorruptExr : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch("exr");
    // Smooth, so ZIP compresses it and zlib's checksum guards the pixels.
    Image im(32, 24, {"R", "G", "B", "A", "Z"});
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x)
        for (int c = 0; c < 5; ++c) im.at(x, y, c) = 0.25f * c + 0.01f * float(x + y);
    im.metadata["reyes:scene"] = "test";
    good_ = (dir_ / "good.exr").string();
    write_exr(good_, im);
    original_ = read_exr(good_);
    bytes_ = slurp(good_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir(const std::string& name) { return (dir_ / name).string(); }
  fs::path dir_;
  std::string good_, bytes_;
  Image original_;
};

TEST_F(CorruptExr, TruncationsAreErrorsAndDiffAnswers65Or66) {
  for (size_t keep :
       {size_t(0), size_t(3), size_t(8), size_t(100), bytes_.size() / 2, bytes_.size() - 1}) {
    spit(dir("cut.exr"), bytes_.substr(0, keep));
    EXPECT_THROW(read_exr(dir("cut.exr")), ImageError) << "cut to " << keep;
  }
  auto run = [&](const std::string& args) {
    const int rc = std::system((std::string(REYES_BIN) + " " + args + " > /dev/null 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  EXPECT_EQ(run("diff " + dir("cut.exr") + " " + good_), kExitBadInput);
  EXPECT_EQ(run("diff " + good_ + " " + dir("absent.exr")), kExitNoInput);
}

TEST_F(CorruptExr, BitFlipsAreErrorsOrNeverPassAsTheSameImage) {
  // EXR has no checksum of its own, so reyes writes one (reyes:checksum over the size, channel
  // names, values and metadata): a flip in the pixels or the metadata is an error. What is
  // left is harmless (header fields reyes does not read, such as the display window), or a
  // different channel list, which `reyes diff` calls not comparable (exit 3).
  size_t errors = 0, harmless = 0, not_comparable = 0;
  for (size_t pos = 0; pos < bytes_.size(); ++pos) {
    std::string flipped = bytes_;
    flipped[pos] = char(flipped[pos] ^ (1 << (pos % 8)));
    spit(dir("flip.exr"), flipped);
    try {
      const Image im = read_exr(dir("flip.exr"));
      if (im.width != original_.width || im.height != original_.height ||
          im.channels != original_.channels) {
        ++not_comparable;
        continue;
      }
      ASSERT_EQ(im.data, original_.data) << "byte " << pos << ": other pixels, no error";
      ASSERT_EQ(im.metadata, original_.metadata) << "byte " << pos << ": other metadata";
      ++harmless;
    } catch (const ImageError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 0u);
  std::cout << "EXR flips: " << errors << " errors, " << not_comparable << " not comparable, "
            << harmless << " harmless of " << bytes_.size() << "\n";
  EXPECT_LT(harmless, bytes_.size() / 10);
}

TEST_F(CorruptExr, AVersionThisReaderDoesNotKnowIsAnError) {
  std::string v = bytes_;
  v[4] = 3;  // the version byte after the magic number
  spit(dir("v3.exr"), v);
  EXPECT_THROW(read_exr(dir("v3.exr")), ImageError);
}

}  // namespace
}  // namespace reyes
