// The pixel filters against closed forms written here: each type's weights integrate to its
// documented integral (box w*h, triangle w*h/4, gaussian w*h*(pi/8)*erf(sqrt 2)^2, radial
// Catmull-Rom 7*pi/30), the support is half-open like the fill rule, and the Filter stage's
// pixels equal a direct weighted sum over the samples computed in the test. flat_patch, which
// promises exact 0/1 pixels, keeps that promise.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <string>
#include <vector>

#include "reyes/cpu/cpu_renderer.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/scene/rib_parser.h"
#include "test_scenes.h"

namespace reyes {
namespace {

const double kPi = 3.14159265358979323846;

// The filter functions as docs/rib-subset.md states them, written independently of
// pixel_filter.h. (x, y) in pixels from the pixel centre; zero outside [-w/2, w/2) x [-h/2, h/2).
double documented_weight(FilterType type, double w, double h, double x, double y) {
  const double hx = w / 2, hy = h / 2;
  if (x < -hx || x >= hx || y < -hy || y >= hy) return 0;
  switch (type) {
    case FilterType::kBox:
      return 1;
    case FilterType::kTriangle:
      return (1 - std::fabs(x) / hx) * (1 - std::fabs(y) / hy);
    case FilterType::kGaussian:
      return std::exp(-2 * ((x / hx) * (x / hx) + (y / hy) * (y / hy)));
    case FilterType::kCatmullRom: {
      const double r = std::hypot(x, y);
      if (r < 1) return 1.5 * r * r * r - 2.5 * r * r + 1;
      if (r < 2) return -0.5 * r * r * r + 2.5 * r * r - 4 * r + 2;
      return 0;
    }
  }
  return 0;
}

double documented_integral(FilterType type, double w, double h) {
  switch (type) {
    case FilterType::kBox:
      return w * h;
    case FilterType::kTriangle:
      return w * h / 4;
    case FilterType::kGaussian: {
      const double e = std::erf(std::sqrt(2.0));
      return w * h * (kPi / 8) * e * e;
    }
    case FilterType::kCatmullRom:
      return 7 * kPi / 30;  // for a support of at least 4 x 4, which holds the whole disc r < 2
  }
  return 0;
}

struct FilterCase {
  FilterType type;
  float w, h;
};

const char* type_name(FilterType t) {
  switch (t) {
    case FilterType::kBox:
      return "box";
    case FilterType::kTriangle:
      return "triangle";
    case FilterType::kGaussian:
      return "gaussian";
    default:
      return "catmull-rom";
  }
}

void PrintTo(const FilterCase& c, std::ostream* os) {
  *os << type_name(c.type) << " " << c.w << "x" << c.h;
}

std::string filter_case_name(const ::testing::TestParamInfo<FilterCase>& info) {
  std::string n = std::string(type_name(info.param.type)) + "_" + std::to_string(info.index);
  for (char& ch : n)
    if (ch == '-') ch = '_';
  return n;
}

const FilterCase kFilters[] = {
    {FilterType::kBox, 1, 1},          {FilterType::kBox, 2, 3},
    {FilterType::kBox, 1.5f, 0.75f},   {FilterType::kTriangle, 2, 2},
    {FilterType::kTriangle, 3, 1.5f},  {FilterType::kGaussian, 2, 2},
    {FilterType::kGaussian, 3, 1.25f}, {FilterType::kCatmullRom, 4, 4},
};

class FilterTableCase : public ::testing::TestWithParam<FilterCase> {};

// The table holds the weight at every whole fixed-point offset; its sum times (1/256)^2 is the
// trapezoid rule of the filter's integral (exact for box and triangle, whose lattice sums are
// exact: a closed support would count one extra row and column).
TEST_P(FilterTableCase, WeightsIntegrateAsDocumented) {
  const FilterCase c = GetParam();
  const FilterTable t = filter_table_for(PixelFilter{c.type, c.w, c.h});
  const int tw = 2 * t.tx + 1;
  ASSERT_EQ(t.weights.size(), size_t(tw) * size_t(2 * t.ty + 1));
  double sum = 0, worst_point = 0;
  for (int iy = -t.ty; iy <= t.ty; ++iy)
    for (int ix = -t.tx; ix <= t.tx; ++ix) {
      const double w = t.weights[size_t(iy + t.ty) * size_t(tw) + size_t(ix + t.tx)];
      sum += w;
      const double expected =
          documented_weight(c.type, c.w, c.h, ix / double(kSubpixel), iy / double(kSubpixel));
      worst_point = std::max(worst_point, std::fabs(w - expected));
    }
  EXPECT_LT(worst_point, 1e-6) << "a table entry differs from the documented formula";
  const double integral = sum / (double(kSubpixel) * kSubpixel);
  const double expected = documented_integral(c.type, c.w, c.h);
  const bool exact = c.type == FilterType::kBox || c.type == FilterType::kTriangle;
  EXPECT_NEAR(integral, expected, exact ? 1e-9 * expected : 1e-4 * expected);
}

// Half-open support: the box weighs offsets [-w/2, w/2), so the sample at exactly +w/2 has
// weight 0 and the one at -w/2 has weight 1.
TEST_P(FilterTableCase, SupportIsHalfOpen) {
  const FilterCase c = GetParam();
  const PixelFilter f{c.type, c.w, c.h};
  const float hx = c.w / 2, hy = c.h / 2;
  EXPECT_EQ(pixel_filter_weight(f, hx, 0), 0.0f);
  EXPECT_EQ(pixel_filter_weight(f, 0, hy), 0.0f);
  EXPECT_EQ(pixel_filter_weight(f, 0, 0), 1.0f);
  if (c.type == FilterType::kBox) {
    EXPECT_EQ(pixel_filter_weight(f, -hx, 0), 1.0f);
    EXPECT_EQ(pixel_filter_weight(f, 0, -hy), 1.0f);
  }
}

INSTANTIATE_TEST_SUITE_P(Filters, FilterTableCase, ::testing::ValuesIn(kFilters), filter_case_name);

// A constant white surface covering x >= 10 px (a pixel boundary) of a 24x16 orthographic
// frame, 3x2 strata (so x and y differ): every pixel of the render equals the weighted sum
// over the samples around it, computed here with the documented weights and the exact
// coverage (a sample is covered iff its x >= 10 px).
class FilterStageCase : public ::testing::TestWithParam<FilterCase> {};

TEST_P(FilterStageCase, PixelsAreTheWeightedSumOfTheirSamples) {
  const FilterCase c = GetParam();
  const int W = 24, H = 16;
  Scene scene = test::orthographic_raster_scene(W, H, 1);
  scene.options.pixel_samples_x = 3;
  scene.options.pixel_samples_y = 2;
  scene.options.filter = PixelFilter{c.type, c.w, c.h};
  Primitive prim;
  prim.material = 1;  // constant, Cs = 1
  prim.patch = test::flat_patch(10, -4, 40, H + 4, 5);
  scene.primitives.push_back(prim);
  RenderSettings settings;
  const FrameOutput out = render_cpu(scene, settings);
  const SamplerParams sp = sampler_for(scene, settings);
  const int reach = int(std::ceil(std::max(c.w, c.h) / 2)) + 1;
  double worst = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double wsum = 0, covered = 0;
      for (int ny = std::max(0, y - reach); ny <= std::min(H - 1, y + reach); ++ny)
        for (int nx = std::max(0, x - reach); nx <= std::min(W - 1, x + reach); ++nx)
          for (int s = 0; s < sp.spp(); ++s) {
            const SampleRecord r = make_sample(sp, nx, ny, s);
            const double dx = (r.x - (x * kSubpixel + kSubpixel / 2)) / double(kSubpixel);
            const double dy = (r.y - (y * kSubpixel + kSubpixel / 2)) / double(kSubpixel);
            const double w = documented_weight(c.type, c.w, c.h, dx, dy);
            wsum += w;
            if (r.x >= 10 * kSubpixel) covered += w;
          }
      const double expected = wsum > 0 ? covered / wsum : 0;
      for (int ch = 0; ch < 4; ++ch) {
        const double got = out.image.at(x, y, ch);
        worst = std::max(worst, std::fabs(got - expected));
        ASSERT_NEAR(got, expected, 2e-6) << "pixel " << x << "," << y << " channel " << ch;
      }
    }
  EXPECT_LT(worst, 2e-6);
}

INSTANTIATE_TEST_SUITE_P(Filters, FilterStageCase, ::testing::ValuesIn(kFilters), filter_case_name);

// fixtures/flat_patch.rib promises (in its header) a white square x, y in [64, 192) on black,
// with a 1x1 box filter: every pixel exactly 0 or 1, 16384 white pixels, Z exactly 5 inside.
TEST(FlatPatchFixture, PixelsAreExactlyZeroOrOne) {
  const Scene scene = parse_rib_file(std::string(REYES_FIXTURES_DIR) + "/flat_patch.rib");
  const FrameOutput out = render_cpu(scene, RenderSettings{});
  const Image& im = out.image;
  ASSERT_EQ(im.width, 256);
  ASSERT_EQ(im.height, 256);
  int white = 0, wrong = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const bool inside = x >= 64 && x < 192 && y >= 64 && y < 192;
      const float v = inside ? 1.0f : 0.0f;
      bool bad = im.at(x, y, 4) != (inside ? 5.0f : FLT_MAX);
      for (int ch = 0; ch < 4; ++ch) bad = bad || im.at(x, y, ch) != v;
      white += im.at(x, y, 0) == 1.0f;
      if (bad && ++wrong <= 5)
        ADD_FAILURE() << "pixel " << x << "," << y << ": R " << im.at(x, y, 0) << " A "
                      << im.at(x, y, 3) << " Z " << im.at(x, y, 4);
    }
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(white, 16384);
}

}  // namespace
}  // namespace reyes
