// The expectation checker itself, on images made here: which pixels a region holds (counted by
// hand), what each kind of expectation passes and fails, and clear errors for bad specs.
#include "reyes/compare/expectations.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>

namespace reyes {
namespace {

// 20x10, alpha 1 and Z 5 left of x = 8, empty (alpha 0, Z FLT_MAX) right of it; R = x / 20.
Image half_covered() {
  Image im(20, 10, {"R", "G", "B", "A", "Z"});
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x) {
      im.at(x, y, 0) = x / 20.0f;
      im.at(x, y, 3) = x < 8 ? 1.0f : 0.0f;
      im.at(x, y, 4) = x < 8 ? 5.0f : FLT_MAX;
    }
  return im;
}

ExpectationResult check(const nlohmann::json& e, const Image& im) {
  const std::vector<ExpectationResult> r =
      check_expectations({{"expectations", nlohmann::json::array({e})}}, im, "test.json");
  EXPECT_EQ(r.size(), 1u);
  return r.at(0);
}

TEST(Expectations, RegionsHoldTheirWholePixels) {
  const Image im = half_covered();
  // [0, 0.4) x [0, 1) of 20x10: columns 0..7, 80 pixels.
  ExpectationResult r =
      check({{"region", {{"rect", {0, 0, 0.4, 1}}}}, {"channel", "A"}, {"min", 1}, {"max", 1}}, im);
  EXPECT_TRUE(r.passed) << r.detail;
  EXPECT_EQ(r.checked, 80u);
  // A margin of 1 px: columns 1..6, rows 1..8.
  r = check(
      {{"region", {{"rect", {0, 0, 0.4, 1}}, {"margin_pixels", 1}}}, {"channel", "A"}, {"min", 1}},
      im);
  EXPECT_EQ(r.checked, 48u);
  // One column too far: column 8 is empty, 10 pixels fail, the first at (8, 0).
  r = check({{"region", {{"rect", {0, 0, 0.45, 1}}}}, {"channel", "A"}, {"min", 1}}, im);
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(r.failing, 10u);
  EXPECT_EQ(r.first_x, 8);
  EXPECT_EQ(r.first_y, 0);
  // A disc of radius 2 px (0.2 of the height) about (5, 5): the 2x2 pixels (4..5, 4..5), whose
  // farthest corners are sqrt(2) away, and no others (the next ones reach sqrt(10) > 2).
  r = check({{"region", {{"disc", {0.25, 0.5, 0.2}}}}, {"channel", "A"}, {"min", 1}}, im);
  EXPECT_EQ(r.checked, 4u);
  // Outside a disc of radius 9 px about (0, 5): pixels whose nearest point is 9 px away or
  // more, columns 9..19 (column 8 comes within sqrt(8^2 + 4^2) < 9 at its ends).
  r = check({{"region", {{"outside_disc", {0, 0.5, 0.9}}}}, {"channel", "A"}, {"max", 0}}, im);
  EXPECT_TRUE(r.passed) << r.detail;
  EXPECT_EQ(r.checked, 110u);
}

TEST(Expectations, CoveredOnlyFullyCoveredOnlyAndFraction) {
  Image im = half_covered();
  // Z of covered pixels only (those with a finite Z).
  ExpectationResult r =
      check({{"channel", "Z"}, {"min", 5}, {"max", 5}, {"covered_only", true}}, im);
  EXPECT_TRUE(r.passed) << r.detail;
  EXPECT_EQ(r.checked, 80u);
  // R in fully covered pixels: x / 20 for x < 8, so below 0.4.
  r = check({{"channel", "R"}, {"max", 0.36}, {"fully_covered_only", true}}, im);
  EXPECT_TRUE(r.passed) << r.detail;
  im.at(3, 3, 0) = NAN;
  r = check({{"channel", "R"}, {"max", 0.36}, {"fully_covered_only", true}}, im);
  EXPECT_FALSE(r.passed) << "NaN must fail";
  r = check({{"covered_fraction", {{"min", 0.4}, {"max", 0.4}}}}, im);
  EXPECT_TRUE(r.passed) << r.detail;
  r = check({{"covered_fraction", {{"min", 0.41}}}}, im);
  EXPECT_FALSE(r.passed);
}

TEST(Expectations, BadSpecsAreClearErrorsAndTinyRegionsNotApplicable) {
  const Image im = half_covered();
  auto throws_with = [&](const nlohmann::json& e, const std::string& needle) {
    try {
      check(e, im);
      ADD_FAILURE() << "no error for " << e.dump();
    } catch (const ExpectationError& x) {
      EXPECT_NE(std::string(x.what()).find("test.json"), std::string::npos) << x.what();
      EXPECT_NE(std::string(x.what()).find(needle), std::string::npos) << x.what();
    }
  };
  throws_with({{"channel", "Q"}, {"min", 0}}, "no channel Q");
  throws_with({{"min", 0}}, "needs \"channel\"");
  throws_with({{"region", {{"square", {0, 0, 1}}}}, {"channel", "A"}}, "region must be");
  throws_with({{"region", {{"rect", {0, 0, 1}}}}, {"channel", "A"}}, "needs 4 numbers");
  EXPECT_THROW(check_expectations(nlohmann::json::object(), im, "test.json"), ExpectationError);
  // A region narrower than a pixel at this resolution is not applicable, and passes.
  const ExpectationResult r =
      check({{"region", {{"rect", {0.5, 0.5, 0.52, 0.52}}}}, {"channel", "A"}, {"min", 1}}, im);
  EXPECT_FALSE(r.applicable);
  EXPECT_TRUE(r.passed);
}

}  // namespace
}  // namespace reyes
