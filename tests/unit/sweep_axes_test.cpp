// The sweep's axis table: parsing --axis, canonical values (one setting, one cache key),
// clear errors, what each axis sets, and the expansion of axes into points.
#include "reyes/compare/sweep_axes.h"

#include <gtest/gtest.h>

#include "reyes/compare/sweep.h"

using reyes::parse_axis_spec;
using reyes::SweepAxisValues;

namespace {

std::string error_of(const std::string& spec) {
  try {
    parse_axis_spec(spec);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SweepAxes, ParsesAndCanonicalises) {
  SweepAxisValues a = parse_axis_spec("shading_rate=0.50,1,1.0,4e0");
  EXPECT_EQ(a.name, "shading_rate");
  EXPECT_EQ(a.values, (std::vector<std::string>{"0.5", "1", "4"}));  // 1 and 1.0 are one value
  EXPECT_EQ(parse_axis_spec("spp=16,4").values, (std::vector<std::string>{"16", "4"}));
  EXPECT_EQ(parse_axis_spec("filter=gaussian,box:1,catmull-rom").values,
            (std::vector<std::string>{"gaussian:2", "box:1", "catmull-rom:4"}));
}

TEST(SweepAxes, RefusesBadInputClearly) {
  EXPECT_NE(error_of("shadingrate=1").find("unknown axis 'shadingrate'"), std::string::npos);
  EXPECT_NE(error_of("shadingrate=1").find("shading_rate"), std::string::npos);  // lists them
  EXPECT_NE(error_of("spp").find("expected NAME=V1,V2"), std::string::npos);
  EXPECT_NE(error_of("spp=4,,8").find("empty value"), std::string::npos);
  EXPECT_NE(error_of("spp=2.5").find("integer from 1 to 1024"), std::string::npos);
  EXPECT_NE(error_of("spp=2000").find("integer from 1 to 1024"), std::string::npos);
  EXPECT_NE(error_of("shading_rate=-1").find("a number > 0"), std::string::npos);
  EXPECT_NE(error_of("shading_rate=nan").find("a number > 0"), std::string::npos);
  EXPECT_NE(error_of("raster=fast").find("bbox, nearest"), std::string::npos);
  EXPECT_NE(error_of("filter=sinc").find("box, triangle, gaussian, catmull-rom"),
            std::string::npos);
  EXPECT_NE(error_of("sampler=stratified").find("coherent, random, repetitive"), std::string::npos);
  EXPECT_NE(error_of("repeat_tile=0").find("integer from 1 to 64"), std::string::npos);
  EXPECT_NE(error_of("shutter=1.5").find("from 0 to 1"), std::string::npos);
  EXPECT_THROW(reyes::normalise_axes({{"spp", {"1"}}, {"spp", {"4"}}}), std::invalid_argument);
}

TEST(SweepAxes, EachAxisSetsWhatItNames) {
  reyes::Scene scene;
  reyes::RenderSettings s;
  const auto apply = [&](const std::string& name, const std::string& value) {
    reyes::find_sweep_axis(name)->apply(parse_axis_spec(name + "=" + value).values[0], scene, s);
  };
  apply("shading_rate", "0.25");
  EXPECT_FLOAT_EQ(scene.options.shading_rate, 0.25f);
  apply("spp", "8");
  EXPECT_EQ(scene.options.pixel_samples_x * scene.options.pixel_samples_y, 8);
  apply("raster", "nearest");
  EXPECT_EQ(s.rasterizer, reyes::Rasterizer::kNearest);
  apply("precision", "double");
  EXPECT_EQ(s.precision, reyes::Precision::kDouble);
  apply("grid_size", "64");
  EXPECT_EQ(scene.options.grid_size, 64);
  apply("sampler", "repetitive");
  EXPECT_EQ(s.time_lens, reyes::TimeLensStrategy::kRepetitive);
  apply("repeat_tile", "8");
  EXPECT_EQ(s.repeat_tile, 8);
  scene.options.shutter_open = 1;
  scene.options.shutter_close = 3;
  apply("shutter", "0.25");
  EXPECT_DOUBLE_EQ(scene.options.shutter_close, 1.5);
  apply("shutter", "0");
  EXPECT_DOUBLE_EQ(scene.options.shutter_close, 1.0);  // a closed shutter: no motion blur
  apply("filter", "box:1");
  EXPECT_EQ(scene.options.filter.type, reyes::FilterType::kBox);
  EXPECT_FLOAT_EQ(scene.options.filter.xwidth, 1.0f);
  EXPECT_FLOAT_EQ(scene.options.filter.ywidth, 1.0f);
}

TEST(SweepAxes, ExpandsEveryCombinationInTableOrder) {
  const auto axes = reyes::normalise_axes({{"raster", {"bbox", "nearest"}}, {"spp", {"1", "4"}}});
  EXPECT_EQ(axes[0].name, "spp");  // table order, whatever the command-line order
  const auto points = reyes::expand_sweep(axes, {reyes::Backend::kCpu, reyes::Backend::kGpu});
  ASSERT_EQ(points.size(), 8u);
  EXPECT_EQ(points[0].label(), "cpu spp=1 raster=bbox");
  EXPECT_EQ(points[1].label(), "cpu spp=1 raster=nearest");
  EXPECT_EQ(points[3].label(), "cpu spp=4 raster=nearest");
  EXPECT_EQ(points[4].label(), "gpu spp=1 raster=bbox");
  EXPECT_EQ(reyes::expand_sweep(reyes::default_sweep_axes(), {reyes::Backend::kCpu}).size(), 18u);
  // A moving scene has no nearest-neighbour fill: its default sweeps the sampler instead.
  const auto moving = reyes::default_sweep_axes(true);
  ASSERT_EQ(moving.size(), 3u);
  EXPECT_EQ(moving[2].name, "sampler");
  for (const auto& axis : moving) EXPECT_NE(axis.name, "raster");
}

}  // namespace
