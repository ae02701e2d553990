// `reyes sweep --extremes`: float against double on generated scenes. Checked against what
// must hold: far translation with the camera following costs float nothing (camera space is
// formed in double); a 0.3-unit relief seen from 1e7 units cannot survive float (its ULP there
// is 1 unit), so the depth family must break down, and before 1e7; a render that throws or
// returns NaN is reported as a failure with its message, never as a small error.
#include "reyes/compare/extremes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "process_helpers.h"
#include "reyes/backend/render.h"

namespace {

const reyes::ExtremeFamily& family(const std::string& name) {
  for (const reyes::ExtremeFamily& f : reyes::extreme_families())
    if (f.name == name) return f;
  throw std::runtime_error("no family " + name);
}

TEST(Extremes, FamiliesCoverTheRangesAsked) {
  EXPECT_EQ(family("translation").values.front(), 1);
  EXPECT_EQ(family("translation").values.back(), 1e7);
  EXPECT_EQ(family("size").values.front(), 1e-6);
  EXPECT_EQ(family("size").values.back(), 1e4);
  EXPECT_EQ(family("shading_rate").values.front(), 0.01);
  EXPECT_EQ(family("shading_rate").values.back(), 1000);
  EXPECT_LE(family("grazing").values.back(), 0.001);
  for (const reyes::ExtremeFamily& f : reyes::extreme_families())
    EXPECT_FALSE(f.scene_rib(f.values.front()).empty()) << f.name;
}

TEST(Extremes, TranslationWithTheCameraFollowingCostsFloatNothing) {
  const auto near = reyes::measure_extreme(family("translation"), 1, 0, reyes::render_frame);
  const auto far = reyes::measure_extreme(family("translation"), 1e7, 0, reyes::render_frame);
  ASSERT_EQ(near["verdict"], "ok") << near.dump();
  ASSERT_EQ(far["verdict"], "ok") << far.dump();
  EXPECT_NEAR(far["error"]["mean_abs_error"].get<double>(),
              near["error"]["mean_abs_error"].get<double>(), 1e-7);
}

TEST(Extremes, DepthBreaksDownWhereFloatCannotHoldTheRelief) {
  const auto& f = family("depth");
  const auto benign = reyes::measure_extreme(f, 1, 0, reyes::render_frame);
  const auto extreme = reyes::measure_extreme(f, 1e7, 0, reyes::render_frame);
  EXPECT_EQ(benign["verdict"], "ok") << benign.dump();
  EXPECT_EQ(extreme["verdict"], "float_inaccurate") << extreme.dump();
  EXPECT_GT(extreme["error"]["mean_abs_error"].get<double>(),
            10 * reyes::kExtremeAcceptableMeanAbs);
  EXPECT_NE(extreme["message"].get<std::string>().find("mean abs error"), std::string::npos);
}

TEST(Extremes, AFailingRenderIsReportedWithItsMessage) {
  const auto& f = family("size");
  const auto throws_in_float = [](const reyes::Scene& s, const reyes::RenderSettings& st) {
    if (st.precision == reyes::Precision::kFloat) throw std::runtime_error("planted: out of range");
    return reyes::render_frame(s, st);
  };
  auto r = reyes::measure_extreme(f, 1, 0, throws_in_float);
  EXPECT_EQ(r["verdict"], "float_failed");
  EXPECT_FALSE(r["acceptable"].get<bool>());
  EXPECT_NE(r["message"].get<std::string>().find("planted: out of range"), std::string::npos);

  const auto nan_in_float = [](const reyes::Scene& s, const reyes::RenderSettings& st) {
    reyes::FrameOutput out = reyes::render_frame(s, st);
    if (st.precision == reyes::Precision::kFloat)
      out.image.data[5] = std::numeric_limits<float>::quiet_NaN();
    return out;
  };
  r = reyes::measure_extreme(f, 1, 0, nan_in_float);
  EXPECT_EQ(r["verdict"], "float_failed");
  EXPECT_NE(r["message"].get<std::string>().find("NaN/Inf"), std::string::npos);
}

TEST(Extremes, ReportMarksTheBreakdownAndKeepsEveryScene) {
  const std::string dir = ::testing::TempDir() + "/extremes_report";
  std::filesystem::remove_all(dir);
  const nlohmann::json r = reyes::run_extremes(dir, 0, reyes::render_frame, nullptr, "test");
  bool depth_seen = false;
  for (const auto& f : r["families"]) {
    EXPECT_EQ(f["points"].size(), family(f["name"].get<std::string>()).values.size());
    for (const auto& p : f["points"])
      EXPECT_TRUE(std::filesystem::exists(p["scene"].get<std::string>()));
    if (f["name"] == "depth") {
      depth_seen = true;
      ASSERT_FALSE(f["breakdown"].is_null());
      EXPECT_LT(f["breakdown"].get<double>(), 1e7);
    }
  }
  EXPECT_TRUE(depth_seen);
  const std::string html = reyes::test::read_text(dir + "/extremes.html");
  EXPECT_NE(html.find("class=\"breakdown\""), std::string::npos);
  EXPECT_EQ(reyes::test::count_of(html, "<svg class=\"plot\""), reyes::extreme_families().size());
}

}  // namespace
