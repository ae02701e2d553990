// The last steps of a pixel against values computed here: Exposure gain gamma (applied to the
// filtered pixel), Z (the nearest covered sample's depth), `--half` (R G B A rounded to half,
// Z kept float) and the PNG preview's sRGB transfer function.
#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "reyes/core/pixel_pipeline.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/io/image_io.h"
#include "reyes/scene/rib_parser.h"
#include "scratch_dir.h"
#include "stb_image_read.h"

namespace reyes {
namespace {

// The EXR's channel names and the channels the shared finish_pixel writes (the GPU sizes its
// image by pixel_channel_count) are one list.
TEST(PixelChannels, NamesAreTheChannelsFinishPixelWrites) {
  for (bool moments : {false, true})
    EXPECT_EQ(int(image_channel_names(moments).size()), pixel_channel_count(moments)) << moments;
}

const double kColor[3] = {0.2, 0.5, 0.9};

// A 32x16 orthographic frame (raster = screen x, 16 - screen y), 4x4 strata, 1x1 box: a
// constant surface of kColor covering raster x >= 10.5, so column 10 is exactly half covered
// (the 8 samples of the right two x strata), columns 11.. fully, 0..9 not at all.
std::string half_covered_scene(const std::string& exposure) {
  std::ostringstream rib;
  rib << "Format 32 16 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\n"
      << exposure << "Projection \"orthographic\"\nScreenWindow 0 32 0 16\nWorldBegin\n"
      << "Surface \"constant\"\nColor [" << kColor[0] << " " << kColor[1] << " " << kColor[2]
      << "]\nPatch \"bilinear\" \"P\" [10.5 -1 5  40 -1 5  10.5 17 5  40 17 5]\nWorldEnd\n";
  return rib.str();
}

double coverage_of_column(int x) {
  return x < 10 ? 0.0 : (x == 10 ? 0.5 : 1.0);
}

struct ExposureCase {
  double gain, gamma;
};

class Exposure : public ::testing::TestWithParam<ExposureCase> {};

// RenderMan's Exposure: pixel = (gain * filtered value) ^ (1 / gamma), on R G B only, after
// filtering (so a half-covered pixel is exposed as a whole, not sample by sample).
TEST_P(Exposure, AppliesGainThenGammaToTheFilteredPixel) {
  const ExposureCase c = GetParam();
  std::ostringstream line;
  line << "Exposure " << c.gain << " " << c.gamma << "\n";
  const Scene scene = parse_rib_string(half_covered_scene(line.str()), "exposure.rib");
  const FrameOutput out = render_cpu(scene, RenderSettings{});
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      const double a = coverage_of_column(x);
      for (int ch = 0; ch < 3; ++ch) {
        const double linear = a * kColor[ch] * c.gain;
        const double expected = linear > 0 ? std::pow(linear, 1 / c.gamma) : 0.0;
        ASSERT_NEAR(out.image.at(x, y, ch), expected, 2e-6 * std::max(1.0, expected))
            << "pixel " << x << "," << y << " channel " << ch;
      }
      ASSERT_EQ(out.image.at(x, y, 3), float(a)) << "alpha is not exposed";
    }
}

INSTANTIATE_TEST_SUITE_P(Pixels, Exposure,
                         ::testing::Values(ExposureCase{1, 1}, ExposureCase{0.5, 1},
                                           ExposureCase{2, 1}, ExposureCase{1, 2.2},
                                           ExposureCase{1.7, 2.2}, ExposureCase{0.8, 0.5}));

// Z is the depth of the nearest covered sample of the pixel. A plane z = 5 + 0.1 x (orthographic,
// so depth is exactly linear across a micropolygon) covering raster x in [0, 20): Z = 5 + 0.1
// times the smallest sample x of the pixel; uncovered pixels hold FLT_MAX.
TEST(PixelZ, IsTheNearestCoveredSampleDepth) {
  const std::string rib =
      "Format 32 16 1\nPixelSamples 3 2\nPixelFilter \"box\" 1 1\nProjection \"orthographic\"\n"
      "ScreenWindow 0 32 0 16\nWorldBegin\nSurface \"constant\"\n"
      "Patch \"bilinear\" \"P\" [0 -1 5  20 -1 7  0 17 5  20 17 7]\nWorldEnd\n";
  const Scene scene = parse_rib_string(rib, "z.rib");
  const RenderSettings settings;
  const FrameOutput out = render_cpu(scene, settings);
  const SamplerParams sp = sampler_for(scene, settings);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      double nearest = INFINITY;
      for (int s = 0; s < sp.spp(); ++s) {
        const SampleRecord r = make_sample(sp, x, y, s);
        const double sx = r.x / double(kSubpixel);
        if (sx < 20) nearest = std::min(nearest, 5 + 0.1 * sx);
      }
      const float z = out.image.at(x, y, 4);
      if (std::isinf(nearest))
        ASSERT_EQ(z, FLT_MAX) << "pixel " << x << "," << y;
      else
        ASSERT_NEAR(z, nearest, 2e-6 * nearest) << "pixel " << x << "," << y;
    }
}

int run_reyes(const std::string& args) {
  const int rc = std::system((std::string(REYES_BIN) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// The pixel type of every channel of an EXR, read with OpenEXR itself.
std::map<std::string, Imf::PixelType> channel_types(const std::string& path) {
  Imf::InputFile file(path.c_str());
  std::map<std::string, Imf::PixelType> types;
  for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it)
    types[it.name()] = it.channel().type;
  return types;
}

// True when `v` is exactly a finite half: at most 11 significant bits and within half's range.
bool is_half_value(float v) {
  if (v == 0) return true;
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  const int exponent = int((bits >> 23) & 255) - 127;
  if (exponent > 15) return false;
  // Normal halves keep 10 fraction bits; subnormals (exponent < -14) keep fewer.
  const int kept = exponent >= -14 ? 10 : 10 - (-14 - exponent);
  if (kept < 0) return false;
  return (bits & ((1u << (23 - kept)) - 1)) == 0;
}

// `reyes render --half`: R G B A stored as half, each the float render's value rounded to the
// nearest half (error at most 2^-11 relative); Z stays float, bit for bit.
TEST(HalfOutput, RoundsRgbaToHalfAndKeepsZFloat) {
  const test::ScratchDir dir;
  std::ofstream(dir.file("scene.rib")) << half_covered_scene("Exposure 1.3 1.7\n");
  ASSERT_EQ(run_reyes("render " + dir.file("scene.rib") + " -q -o " + dir.file("f.exr")), 0);
  ASSERT_EQ(run_reyes("render " + dir.file("scene.rib") + " -q --half -o " + dir.file("h.exr")), 0);
  const auto types = channel_types(dir.file("h.exr"));
  for (const char* c : {"R", "G", "B", "A"}) EXPECT_EQ(types.at(c), Imf::HALF) << c;
  EXPECT_EQ(types.at("Z"), Imf::FLOAT);
  EXPECT_EQ(channel_types(dir.file("f.exr")).at("R"), Imf::FLOAT);
  const Image f = read_exr(dir.file("f.exr")), h = read_exr(dir.file("h.exr"));
  ASSERT_EQ(f.data.size(), h.data.size());
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      for (int ch = 0; ch < 4; ++ch) {
        const float hv = h.at(x, y, ch), fv = f.at(x, y, ch);
        ASSERT_TRUE(is_half_value(hv)) << hv << " at " << x << "," << y;
        ASSERT_LE(std::fabs(hv - fv), std::ldexp(std::fabs(fv), -11)) << x << "," << y;
      }
      ASSERT_EQ(h.at(x, y, 4), f.at(x, y, 4)) << "Z must stay float";
    }
}

// The sRGB OETF (IEC 61966-2-1) in double, then 8 bits with rounding.
double srgb_code(double linear) {
  const double v = std::isnan(linear) ? 0 : std::min(1.0, std::max(0.0, linear));
  const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
  return 255 * s;
}

// Compares a PNG's bytes with the sRGB codes of `linear` (R G B per pixel, times `gain`).
// Rounding in float and in double may disagree only where the exact code is within 1e-3 of a
// half-integer; everywhere else the byte must be the exact one.
void expect_srgb_png(const std::string& png, const std::vector<double>& linear, int width,
                     int height, double gain) {
  int w = 0, h = 0, n = 0;
  unsigned char* bytes = stbi_load(png.c_str(), &w, &h, &n, 3);
  ASSERT_NE(bytes, nullptr) << png;
  ASSERT_EQ(w, width);
  ASSERT_EQ(h, height);
  int mismatches = 0;
  for (size_t i = 0; i < linear.size(); ++i) {
    const double code = srgb_code(linear[i] * gain);
    const double rounded = std::floor(code + 0.5);
    const bool near_tie = std::fabs(code - std::floor(code) - 0.5) < 1e-3;
    if (bytes[i] != rounded && !(near_tie && std::fabs(bytes[i] - code) < 0.51)) {
      if (++mismatches <= 5)
        ADD_FAILURE() << "value " << linear[i] << ": byte " << int(bytes[i]) << ", sRGB code "
                      << code;
    }
  }
  stbi_image_free(bytes);
  EXPECT_EQ(mismatches, 0);
}

// write_png_preview over a ramp through the linear toe (below 0.0031308), the curve, and values
// outside [0, 1] (clamped; NaN and negatives to 0).
TEST(PngPreview, EncodesWithTheSrgbTransferFunction) {
  const test::ScratchDir dir;
  const int W = 64, H = 8;
  Image im(W, H, {"R", "G", "B", "A"});
  std::vector<double> expected;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c) {
        const int i = (y * W + x) * 3 + c;
        double v = y < 2 ? i * 0.004 / (2 * W * 3) : double(i) / (W * H * 3) * 1.3 - 0.05;
        if (i == 7) v = NAN;
        im.at(x, y, c) = float(v);
        expected.push_back(double(float(v)));
      }
  write_png_preview(dir.file("ramp.png"), im);
  expect_srgb_png(dir.file("ramp.png"), expected, W, H, 1.0);
  write_png_preview(dir.file("gain.png"), im, 2.5f);
  expect_srgb_png(dir.file("gain.png"), expected, W, H, 2.5);
}

// `reyes render --png`: the preview is the sRGB encoding of the image's (exposed) R G B, with
// straight alpha (the EXR's colours are premultiplied by coverage; the PNG's are divided by A
// where 0 < A < 1).
TEST(PngPreview, RenderWritesTheExposedImage) {
  const test::ScratchDir dir;
  std::ofstream(dir.file("scene.rib")) << half_covered_scene("Exposure 1.3 1.7\n");
  ASSERT_EQ(run_reyes("render " + dir.file("scene.rib") + " -q -o " + dir.file("f.exr") +
                      " --png " + dir.file("f.png")),
            0);
  const Image f = read_exr(dir.file("f.exr"));
  std::vector<double> rgb;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const double alpha = f.at(x, y, 3), premultiplied = f.at(x, y, c);
        rgb.push_back(alpha > 0 && alpha < 1 ? premultiplied / alpha : premultiplied);
      }
  expect_srgb_png(dir.file("f.png"), rgb, f.width, f.height, 1.0);
}

}  // namespace
}  // namespace reyes
