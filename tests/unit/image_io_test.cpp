// EXR and PNG input/output: round trips, channel order, metadata, atomic writes, bad files.
#include "reyes/io/image_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "scratch_dir.h"
#include "stb_image_read.h"

namespace fs = std::filesystem;
using reyes::ExrPixelType;
using reyes::Image;
using reyes::ImageError;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

int count_files(const fs::path& d) {
  int n = 0;
  for (auto& e : fs::directory_iterator(d)) {
    (void)e;
    ++n;
  }
  return n;
}

Image random_image(int w, int h, std::vector<std::string> channels, unsigned seed) {
  Image im(w, h, std::move(channels));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.0f, 4.0f);
  for (float& v : im.data) v = u(rng);
  return im;
}

void expect_error_naming(const std::string& path, const std::string& fragment) {
  try {
    reyes::read_exr(path);
    FAIL() << "read_exr(" << path << ") did not throw";
  } catch (const ImageError& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  }
}

}  // namespace

TEST(ImageIo, FloatRoundTripKeepsEveryChannelAndMetadata) {
  const reyes::test::ScratchDir scratch;
  const fs::path d = scratch.path();
  Image im = random_image(7, 5, {"R", "G", "B", "A", "Z", "R.sum", "count"}, 1);
  im.at(3, 2, 4) = 1e30f;  // Z far away, still float
  im.metadata["reyes:scene"] = "teapot.rib";
  im.metadata["reyes:command"] = "reyes render --spp 16 teapot.rib";
  std::string path = (d / "a.exr").string();
  reyes::write_exr(path, im, ExrPixelType::kFloat);
  Image back = reyes::read_exr(path);
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 5);
  std::vector<std::string> order = {"R", "G", "B", "A", "Z", "R.sum", "count"};
  EXPECT_EQ(back.channels, order);
  ASSERT_EQ(back.data.size(), im.data.size());
  for (size_t i = 0; i < im.data.size(); ++i) ASSERT_EQ(back.data[i], im.data[i]) << i;
  EXPECT_EQ(back.metadata.at("reyes:scene"), "teapot.rib");
  EXPECT_EQ(back.metadata.at("reyes:command"), "reyes render --spp 16 teapot.rib");
  EXPECT_EQ(count_files(d), 1) << "no temporary file left behind";
}

TEST(ImageIo, HalfRoundTripRoundsColourButNotZOrExtras) {
  const reyes::test::ScratchDir scratch;
  const fs::path d = scratch.path();
  Image im = random_image(9, 4, {"R", "G", "B", "A", "Z", "extra"}, 2);
  std::string path = (d / "h.exr").string();
  reyes::write_exr(path, im, ExrPixelType::kHalf);
  Image back = reyes::read_exr(path);
  ASSERT_EQ(back.channels, im.channels);
  bool some_rounded = false;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int c = 0; c < im.channel_count(); ++c) {
        float a = im.at(x, y, c), b = back.at(x, y, c);
        if (c < 4) {
          EXPECT_NEAR(b, a, std::fabs(a) * (1.0f / 1024.0f) + 1e-7f);  // half: 11-bit mantissa
          some_rounded |= a != b;
        } else {
          EXPECT_EQ(a, b) << "Z and extra channels are float";
        }
      }
  EXPECT_TRUE(some_rounded) << "R G B A were written as half";
}

TEST(ImageIo, ChannelsComeBackInCanonicalOrder) {
  const reyes::test::ScratchDir scratch;
  const fs::path d = scratch.path();
  Image im = random_image(3, 3, {"zeta", "B", "A", "count", "R", "Z", "G", "B.sum"}, 3);
  std::string path = (d / "o.exr").string();
  reyes::write_exr(path, im);
  Image back = reyes::read_exr(path);
  std::vector<std::string> order = {"R", "G", "B", "A", "Z", "B.sum", "count", "zeta"};
  ASSERT_EQ(back.channels, order);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < im.channel_count(); ++c)
        EXPECT_EQ(back.at(x, y, back.channel_index(im.channels[size_t(c)])), im.at(x, y, c));
}

TEST(ImageIo, WriteIntoMissingDirectoryThrowsAndCreatesNothing) {
  const reyes::test::ScratchDir scratch;
  const fs::path d = scratch.path();
  fs::path path = d / "no" / "such" / "dir" / "a.exr";
  Image im = random_image(2, 2, {"R", "G", "B", "A"}, 4);
  EXPECT_THROW(reyes::write_exr(path.string(), im), ImageError);
  EXPECT_THROW(reyes::write_png_preview((d / "no" / "a.png").string(), im), ImageError);
  EXPECT_FALSE(fs::exists(d / "no"));
  EXPECT_EQ(count_files(d), 0);
}

TEST(ImageIo, FailedWriteLeavesExistingFileUntouched) {
  const reyes::test::ScratchDir scratch;
  const fs::path d = scratch.path();
  std::string path = (d / "keep.exr").string();
  reyes::write_exr(path, random_image(4, 4, {"R", "G", "B", "A"}, 5));
  std::string before = slurp(path);

  Image bad = random_image(4, 4, {"R", "G", "B", "A"}, 6);
  bad.data.resize(bad.data.size() - 3);  // inconsistent with 4x4x4
  try {
    reyes::write_exr(path, bad);
    FAIL() << "no throw";
  } catch (const ImageError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  Image dup = random_image(4, 4, {"R", "G", "R"}, 7);
  EXPECT_THROW(reyes::write_exr(path, dup), ImageError);
  EXPECT_THROW(reyes::write_png_rgb((d / "keep.png").string(), 4, 4, {1, 2, 3}), ImageError);
  EXPECT_EQ(slurp(path), before);
  EXPECT_EQ(count_files(d), 1) << "no temporary file left behind";
}

TEST(ImageIo, FailedRenameRemovesTheTemporaryFile) {
  const reyes::test::ScratchDir scratch;
  const fs::path d = scratch.path();
  fs::create_directories(d / "occupied.exr" / "child");  // a non-empty directory: rename fails
  EXPECT_THROW(
      reyes::write_exr((d / "occupied.exr").string(), random_image(2, 2, {"R", "G", "B"}, 8)),
      ImageError);
  EXPECT_EQ(count_files(d), 1);
  EXPECT_TRUE(fs::is_directory(d / "occupied.exr" / "child"));
}

TEST(ImageIo, OverwritingReplacesTheFile) {
  const reyes::test::ScratchDir scratch;
  const fs::path d = scratch.path();
  std::string path = (d / "x.exr").string();
  reyes::write_exr(path, random_image(2, 2, {"R"}, 9));
  Image second = random_image(3, 1, {"R", "G", "B", "A"}, 10);
  reyes::write_exr(path, second);
  Image back = reyes::read_exr(path);
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.data, second.data);
}

TEST(ImageIo, MissingNonExrAndTruncatedFilesAreClearErrors) {
  const reyes::test::ScratchDir scratch;
  const fs::path d = scratch.path();
  expect_error_naming((d / "absent.exr").string(), "No such file");

  std::string text = (d / "text.exr").string();
  std::ofstream(text) << "this is not an image\n";
  expect_error_naming(text, "not an OpenEXR file");

  std::string empty = (d / "empty.exr").string();
  std::ofstream(empty).close();
  expect_error_naming(empty, "not an OpenEXR file");

  std::string good = (d / "good.exr").string();
  Image im = random_image(64, 64, {"R", "G", "B", "A", "Z"}, 11);
  reyes::write_exr(good, im);
  std::string bytes = slurp(good);
  for (double fraction : {0.5, 0.9, 0.02}) {
    std::string cut = (d / ("cut" + std::to_string(int(fraction * 100)) + ".exr")).string();
    std::ofstream(cut, std::ios::binary)
        .write(bytes.data(), std::streamsize(bytes.size() * fraction));
    try {
      reyes::read_exr(cut);
      FAIL() << "truncated file " << cut << " read without error";
    } catch (const ImageError& e) {
      EXPECT_NE(std::string(e.what()).find(cut), std::string::npos) << e.what();
    }
  }
  expect_error_naming(d.string(), "directory");
}

TEST(ImageIo, PngPreviewIsSrgbEncodedAndClamped) {
  const reyes::test::ScratchDir scratch;
  const fs::path d = scratch.path();
  Image im(4, 1, {"R", "G", "B", "A"});
  float values[4] = {0.0f, 0.5f, 1.0f, 7.0f};
  for (int x = 0; x < 4; ++x) {
    im.at(x, 0, 0) = values[x];
    im.at(x, 0, 1) = values[x] * 0.25f;
    im.at(x, 0, 2) = -1.0f;
    im.at(x, 0, 3) = 0.0f;
  }
  im.at(0, 0, 0) = std::nanf("");
  std::string path = (d / "p.png").string();
  reyes::write_png_preview(path, im, 1.0f);
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(path.c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(w, 4);
  EXPECT_EQ(h, 1);
  EXPECT_EQ(px[0], 0);        // NaN -> 0
  EXPECT_EQ(px[3 * 1], 188);  // sRGB(0.5) = 0.7354
  EXPECT_EQ(px[3 * 2], 255);
  EXPECT_EQ(px[3 * 3], 255);      // clamped
  EXPECT_EQ(px[3 * 2 + 1], 137);  // sRGB(0.25) = 0.5371
  EXPECT_EQ(px[2], 0);            // negative -> 0
  stbi_image_free(px);

  reyes::write_png_preview(path, im, 2.0f);  // gain, overwriting
  px = stbi_load(path.c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(px[3 * 1], 255);
  EXPECT_EQ(px[3 * 1 + 1], 137);  // 0.125 * 2
  stbi_image_free(px);
  EXPECT_EQ(count_files(d), 1);
}

TEST(ImageIo, PngRgbWritesBytesVerbatim) {
  const reyes::test::ScratchDir scratch;
  const fs::path d = scratch.path();
  std::vector<unsigned char> rgb = {255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30};
  std::string path = (d / "rgb.png").string();
  reyes::write_png_rgb(path, 2, 2, rgb);
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(path.c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  ASSERT_EQ(w * h, 4);
  EXPECT_EQ(std::vector<unsigned char>(px, px + 12), rgb);
  stbi_image_free(px);
}
