// report.html renders in headless Chromium (Debian's `chromium`): the screenshot is not blank
// and the page logs no console errors. Skips when chromium is not installed (scripts/test
// installs it). Also checks the page is self-contained: no network references.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "process_helpers.h"
#include "scratch_dir.h"

#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>  // tests do not get STB_INCLUDE_DIR; Debian puts stb in /usr/include/stb

namespace {

int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(ReportHtml, SelfContained) {
  const reyes::test::ScratchDir scratch;
  const std::string dir = scratch.str();
  ASSERT_EQ(run(std::string(REYES_BIN) + " verify " + REYES_FIXTURES_DIR +
                "/sphere.rib --resolution 96x96 --spp 4 -q --report " + dir + " > /dev/null 2>&1"),
            0);
  const std::string html = slurp(dir + "/report.html");
  ASSERT_FALSE(html.empty());
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_NE(html.find("oracle (cpu)"), std::string::npos);
}

TEST(ReportHtml, RendersInHeadlessChromium) {
  if (!reyes::test::chromium_available())
    GTEST_SKIP() << "chromium is not on PATH (scripts/test installs Debian's chromium)";
  const reyes::test::ScratchDir scratch;
  const std::string dir = scratch.str();
  ASSERT_EQ(
      run(std::string(REYES_BIN) + " verify " + REYES_FIXTURES_DIR +
          "/teapot.rib --resolution 128x128 --spp 4 -q --report " + dir + " > /dev/null 2>&1"),
      0);
  const std::string html = std::filesystem::absolute(dir + "/report.html").string();
  const std::string shot = dir + "/screenshot.png", log = dir + "/chromium.log";
  const int rc = reyes::test::chromium_screenshot(html, shot, 1200, 900, log);
  ASSERT_EQ(rc, 0) << slurp(log);
  // Console errors appear as "CONSOLE(...)" / "Uncaught" lines with --enable-logging.
  const std::string text = slurp(log);
  EXPECT_EQ(text.find("Uncaught"), std::string::npos) << text;
  EXPECT_EQ(text.find(":CONSOLE("), std::string::npos) << text;
  EXPECT_EQ(text.find("Not allowed to load"), std::string::npos) << text;

  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(shot.c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr) << "no screenshot: " << text;
  EXPECT_EQ(w, 1200);
  EXPECT_EQ(h, 900);
  // Not blank: many distinct colours and a good share of non-background pixels.
  size_t non_bg = 0, dark = 0;
  for (int i = 0; i < w * h; ++i) {
    const unsigned char r = px[i * 3], g = px[i * 3 + 1], b = px[i * 3 + 2];
    non_bg += !(r >= 245 && g >= 245 && b >= 245);
    dark += r < 60 && g < 60 && b < 60;
  }
  stbi_image_free(px);
  EXPECT_GT(non_bg, size_t(w * h) / 50) << "screenshot looks blank";
  EXPECT_GT(dark, size_t(1000)) << "no text or images drawn";

  // --dump-dom: the DOM really holds the report (headings, embedded images).
  const std::string dom = dir + "/dom.html";
  ASSERT_EQ(reyes::test::chromium_dump_dom(html, dom, dir + "/dom.log"), 0);
  const std::string d = slurp(dom);
  EXPECT_NE(d.find("oracle (cpu)"), std::string::npos);
  EXPECT_NE(d.find("<img"), std::string::npos);
}

}  // namespace
