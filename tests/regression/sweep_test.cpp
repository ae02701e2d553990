// `reyes sweep` end to end on a small scene: a two-by-two sweep, its outputs, properties the
// numbers must have, the cache (a rerun renders nothing; an interrupted sweep continues), a
// failing point reported and not fatal, and report.html in headless Chromium.
#include "reyes/compare/sweep.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "process_helpers.h"
// Declarations only: report_html_test.cpp, in the same executable, defines the implementation.
#include <stb/stb_image.h>

#include "reyes/backend/render.h"
#include "reyes/compare/sweep_report.h"
#include "reyes/scene/rib_parser.h"

namespace fs = std::filesystem;
using reyes::test::count_of;
using reyes::test::read_text;
using reyes::test::run_command;

namespace {

const std::string kScene = std::string(REYES_FIXTURES_DIR) + "/sphere.rib";

std::string sweep_command(const std::string& dir) {
  return std::string(REYES_BIN) + " sweep " + kScene +
         " --resolution 48x48 --axis shading_rate=1,0.5 --axis spp=1,4 --frames 1 --report " + dir;
}

const nlohmann::json* point_with(const nlohmann::json& points, const std::string& sr,
                                 const std::string& spp) {
  for (const auto& p : points)
    if (p["values"]["shading_rate"] == sr && p["values"]["spp"] == spp) return &p;
  return nullptr;
}

TEST(Sweep, TwoByTwoOnASmallScene) {
  const std::string dir = ::testing::TempDir() + "/sweep_2x2";
  fs::remove_all(dir);
  const std::string log = dir + ".log";
  ASSERT_EQ(run_command(sweep_command(dir) + " > " + log + " 2>&1"), 0) << read_text(log);
  const std::string out = read_text(log);
  EXPECT_NE(out.find("reference: rendering"), std::string::npos) << out;
  EXPECT_NE(out.find("[sweep 4/4]"), std::string::npos) << out;  // progress on stderr

  const nlohmann::json report = nlohmann::json::parse(read_text(dir + "/report.json"));
  const auto& points = report["points"];
  ASSERT_EQ(points.size(), 4u);
  for (const auto& p : points) {
    ASSERT_EQ(p["status"], "ok") << p.dump();
    EXPECT_GT(p["median_ms"].get<double>(), 0);
    EXPECT_GT(p["micropolygons"].get<uint64_t>(), 0u);
    EXPECT_GT(p["peak_rss_bytes"].get<uint64_t>(), 0u);
    EXPECT_TRUE(fs::exists(dir + "/points/" + p["key"].get<std::string>() + ".png"));
    EXPECT_TRUE(fs::exists(dir + "/points/" + p["key"].get<std::string>() + ".heat.png"));
  }
  // Properties the measurements must have, whatever the machine: halving the shading rate
  // about doubles the micropolygons; four times the samples covers about four times as many
  // (tests grow less: only the strata a micropolygon's bound meets are tested) and (Monte
  // Carlo) lowers the error against the 256-spp reference.
  for (const char* sr : {"1", "0.5"}) {
    const auto* one = point_with(points, sr, "1");
    const auto* four = point_with(points, sr, "4");
    ASSERT_TRUE(one && four);
    EXPECT_LT((*four)["error"]["rmse"].get<double>(), (*one)["error"]["rmse"].get<double>());
    EXPECT_GT((*four)["samples_hit"].get<double>(), 3 * (*one)["samples_hit"].get<double>());
    EXPECT_GT((*four)["samples_tested"].get<double>(), (*one)["samples_tested"].get<double>());
  }
  EXPECT_GT((*point_with(points, "0.5", "1"))["micropolygons"].get<double>(),
            1.4 * (*point_with(points, "1", "1"))["micropolygons"].get<double>());
  // Every metric has a non-empty front, made of ok points.
  for (const auto& [metric, by_backend] : report["fronts"].items()) {
    ASSERT_TRUE(by_backend.contains("cpu")) << metric;
    EXPECT_FALSE(by_backend["cpu"].empty()) << metric;
  }
  const std::string csv = read_text(dir + "/points.csv");
  EXPECT_EQ(count_of(csv, "\n"), 5u) << csv;  // header + 4 points
  EXPECT_EQ(csv.rfind("index,label,backend,shading_rate,spp,status,median_ms", 0), 0u) << csv;

  // A rerun renders nothing: the reference and every point come from the cache.
  ASSERT_EQ(run_command(sweep_command(dir) + " > " + log + " 2>&1"), 0);
  std::string again = read_text(log);
  EXPECT_EQ(count_of(again, "(cached)"), 4u) << again;
  EXPECT_NE(again.find("reference: cached"), std::string::npos) << again;

  // An interrupted sweep (one point's result missing) continues with just that point.
  fs::remove(dir + "/points/" + points[2]["key"].get<std::string>() + ".json");
  ASSERT_EQ(run_command(sweep_command(dir) + " > " + log + " 2>&1"), 0);
  again = read_text(log);
  EXPECT_EQ(count_of(again, "(cached)"), 3u) << again;

  // A changed axis value is a new point, never a stale cache hit.
  ASSERT_EQ(run_command(std::string(REYES_BIN) + " sweep " + kScene +
                        " --resolution 48x48 --axis shading_rate=1,0.5 --axis spp=1,2 --frames 1 "
                        "--report " +
                        dir + " > " + log + " 2>&1"),
            0);
  EXPECT_EQ(count_of(read_text(log), "(cached)"), 2u) << read_text(log);
}

TEST(Sweep, BadInputAndAnUnwritableReportAreClearErrors) {
  const std::string dir = ::testing::TempDir() + "/sweep_bad";
  const std::string log = dir + ".log";
  EXPECT_EQ(run_command(std::string(REYES_BIN) + " sweep " + kScene + " --axis spp=0 --report " +
                        dir + " > " + log + " 2>&1"),
            64);
  EXPECT_NE(read_text(log).find("integer from 1 to 1024"), std::string::npos) << read_text(log);
  EXPECT_EQ(run_command(std::string(REYES_BIN) + " sweep /nonexistent.rib --report " + dir + " > " +
                        log + " 2>&1"),
            66)
      << read_text(log);
  // /proc cannot hold a report directory: "cannot write" (73), for the sweep and --extremes.
  EXPECT_EQ(run_command(std::string(REYES_BIN) + " sweep " + kScene +
                        " --axis spp=1 -q --report /proc/reyes-sweep > " + log + " 2>&1"),
            73);
  EXPECT_NE(read_text(log).find("cannot write the report"), std::string::npos) << read_text(log);
  EXPECT_EQ(run_command(std::string(REYES_BIN) +
                        " sweep --extremes -q --report /proc/reyes-sweep > " + log + " 2>&1"),
            73);
}

// A point whose render throws is recorded as failed with the message; the others are measured
// and the report is still assembled, listing the failure (and not plotting it).
TEST(Sweep, AFailingPointIsReportedNotFatal) {
  const std::string dir = ::testing::TempDir() + "/sweep_failing";
  fs::remove_all(dir);
  reyes::Scene scene = reyes::parse_rib_file(kScene);
  scene.options.xres = scene.options.yres = 32;
  reyes::update_camera(scene.options);
  reyes::SweepPlan plan;
  plan.scene_path = kScene;
  plan.scene_digest = reyes::file_digest(kScene);
  plan.overrides = "test 32x32";
  plan.frames = 1;
  plan.axes = {{"shading_rate", {"1", "0.5"}}, {"spp", {"1", "4"}}};
  plan.points = reyes::expand_sweep(plan.axes, plan.backends);
  reyes::write_plan(dir, plan);
  const auto render = [](const reyes::Scene& s, const reyes::RenderSettings& st) {
    if (s.options.shading_rate == 0.5f && s.options.pixel_samples_x == 2)
      throw std::runtime_error("planted failure for the test");
    return reyes::render_frame(s, st);
  };
  const reyes::Image reference =
      reyes::prepare_reference(plan, scene, reyes::RenderSettings{}, render, dir, nullptr);
  for (size_t i = 0; i < plan.points.size(); ++i) {
    const reyes::SweepPointResult r =
        reyes::run_sweep_point(plan, i, scene, reyes::RenderSettings{}, reference, render, dir);
    if (plan.points[i].label() == "cpu shading_rate=0.5 spp=4") {
      EXPECT_EQ(r.status, "failed");
      EXPECT_EQ(r.message, "planted failure for the test");
    } else {
      EXPECT_EQ(r.status, "ok") << r.message;
    }
  }
  const nlohmann::json report = reyes::assemble_sweep_report(dir);
  EXPECT_EQ(report["counts"]["ok"], 3);
  EXPECT_EQ(report["counts"]["failed"], 1);
  EXPECT_NE(read_text(dir + "/points.csv").find("planted failure for the test"), std::string::npos);
  // A failure is tried again on the next run (it may have been the machine), a result is not.
  const reyes::SweepPointResult retried = reyes::run_sweep_point(
      plan, 3, scene, reyes::RenderSettings{}, reference, reyes::render_frame, dir);
  EXPECT_EQ(retried.status, "ok");
  EXPECT_FALSE(retried.cached);
  EXPECT_TRUE(
      reyes::run_sweep_point(plan, 0, scene, reyes::RenderSettings{}, reference, render, dir)
          .cached);

  // A setting the backend refuses makes the point not applicable (not failed), with the reason.
  fs::remove(dir + "/points/" + reyes::point_key(plan, plan.points[1]) + ".json");
  const auto refuses = [](const reyes::Scene&, const reyes::RenderSettings&) -> reyes::FrameOutput {
    throw reyes::SweepPointNotApplicable("--precision double: the GPU renders in float only");
  };
  const reyes::SweepPointResult na =
      reyes::run_sweep_point(plan, 1, scene, reyes::RenderSettings{}, reference, refuses, dir);
  EXPECT_EQ(na.status, "not_applicable");
  EXPECT_NE(na.message.find("float only"), std::string::npos);
  EXPECT_EQ(reyes::assemble_sweep_report(dir)["counts"]["not_applicable"], 1);
}

// The page draws its plots with its own script: in headless Chromium it must run without a
// console error and draw one circle per measured point in every plot.
TEST(Sweep, ReportHtmlPlotsEveryPointInHeadlessChromium) {
  const std::string dir = ::testing::TempDir() + "/sweep_html";
  fs::remove_all(dir);
  ASSERT_EQ(run_command(sweep_command(dir) + " -q > /dev/null 2>&1"), 0);
  const std::string html = read_text(dir + "/report.html");
  // Self-contained: nothing loaded from anywhere (the SVG namespace URI is a name, not a load).
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  EXPECT_EQ(html.find("url(http"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(count_of(html, "data:image/png;base64,"), 8u);  // thumbnail + heatmap per point
  if (!reyes::test::chromium_available())
    GTEST_SKIP() << "chromium is not on PATH (scripts/test installs Debian's chromium)";
  const std::string dom = dir + "/dom.html", log = dir + "/chromium.log";
  ASSERT_EQ(reyes::test::chromium_dump_dom(dir + "/report.html", dom, log), 0) << read_text(log);
  const std::string text = read_text(log);
  EXPECT_EQ(text.find("Uncaught"), std::string::npos) << text;
  EXPECT_EQ(text.find(":CONSOLE("), std::string::npos) << text;
  const std::string d = read_text(dom);
  for (const reyes::SweepMetric& m : reyes::sweep_metrics()) {
    const size_t start = d.find(std::string("<svg id=\"plot-") + m.key + "\"");
    ASSERT_NE(start, std::string::npos) << "no plot for " << m.key;
    const std::string svg = d.substr(start, d.find("</svg>", start) - start);
    EXPECT_EQ(count_of(svg, "<circle class=\"pt"), 4u) << m.key;
  }
  EXPECT_EQ(count_of(d, "<tr class=\"row ok"), 4u);               // the table, one row a point
  EXPECT_NE(d.find("alt=\"error heatmap\""), std::string::npos);  // the panel shows a point

  // It renders: the screenshot holds the drawn plots (the cpu series' colour), not a blank page.
  const std::string shot = dir + "/screenshot.png";
  ASSERT_EQ(reyes::test::chromium_screenshot(dir + "/report.html", shot, 1200, 900, log), 0)
      << read_text(log);
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(shot.c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr) << read_text(log);
  size_t series_blue = 0;  // #1f77b4
  for (int i = 0; i < w * h; ++i)
    series_blue += std::abs(px[i * 3] - 0x1f) < 12 && std::abs(px[i * 3 + 1] - 0x77) < 12 &&
                   std::abs(px[i * 3 + 2] - 0xb4) < 12;
  stbi_image_free(px);
  EXPECT_GT(series_blue, 200u) << "no plotted points in the screenshot";
}

}  // namespace

namespace {

// The RMSE of each point of a sweep's report, in point order.
std::vector<double> rmses(const std::string& dir) {
  const nlohmann::json report = nlohmann::json::parse(read_text(dir + "/report.json"));
  std::vector<double> out;
  for (const auto& p : report["points"]) out.push_back(p["error"]["rmse"].get<double>());
  return out;
}

// A setting changed between two sweeps into one report directory renders anew: the cached
// points were made under the other setting (displacement and dicing were once missing from the
// cache key, so the second sweep returned the first one's numbers).
TEST(Sweep, ACachedPointNeverOutlivesAChangedSetting) {
  const std::string base = ::testing::TempDir() + "/sweep_settings";
  fs::remove_all(base);
  fs::create_directories(base);
  const std::string scene = std::string(REYES_FIXTURES_DIR) + "/displaced_sphere.rib";
  auto sweep = [&](const std::string& dir, const std::string& extra) {
    const std::string cmd = std::string(REYES_BIN) + " sweep " + scene +
                            " --backend cpu --resolution 32x32 --axis spp=1,4 --frames 1 -q " +
                            extra + " --report " + dir + " > " + dir + ".log 2>&1";
    EXPECT_EQ(run_command(cmd), 0) << read_text(dir + ".log");
    return rmses(dir);
  };
  const std::vector<double> on = sweep(base + "/shared", "");
  for (const std::string setting : {"--displacement off", "--dicing per-leaf"}) {
    const std::string fresh = base + "/fresh" + std::to_string(setting.size());
    const std::vector<double> again = sweep(base + "/shared", setting);
    EXPECT_EQ(again, sweep(fresh, setting)) << setting;
    EXPECT_NE(again, on) << setting << " returned the cached points of the default settings";
    // The plan (what a Slurm job renders from) carries the setting.
    const nlohmann::json plan = nlohmann::json::parse(read_text(base + "/shared/plan.json"));
    const nlohmann::json options = nlohmann::json::parse(plan["overrides"].get<std::string>());
    const std::string name = setting.substr(2, setting.find(' ') - 2);
    EXPECT_EQ(options[name], setting.substr(setting.find(' ') + 1)) << plan.dump();
  }
}

}  // namespace
