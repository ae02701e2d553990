// Running the `reyes` tool and headless Chromium from tests, and reading what they wrote.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace reyes::test {

// The command's exit status (-1 when it did not exit normally).
inline int run_command(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

inline bool chromium_available() {
  return run_command("command -v chromium > /dev/null 2>&1") == 0;
}

// Loads `html` in headless Chromium (no network, a throwaway profile under `scratch`), writes
// the DOM after the page's scripts ran to `dom` and the browser's log (console messages
// included) to `log`. Returns chromium's exit status.
inline int chromium_dump_dom(const std::string& html, const std::string& scratch,
                             const std::string& dom, const std::string& log) {
  const std::string profile = scratch + "/chromium-profile";
  std::filesystem::create_directories(profile);
  const std::string flags =
      "--headless --no-sandbox --disable-gpu --disable-background-networking "
      "--disable-component-update --disable-sync --no-first-run --enable-logging=stderr --v=0 "
      "--user-data-dir=" +
      profile;
  return run_command("timeout 120 chromium " + flags + " --dump-dom file://" +
                     std::filesystem::absolute(html).string() + " > " + dom + " 2> " + log);
}

// Like chromium_dump_dom, but a screenshot of a `width` x `height` window to `png`.
inline int chromium_screenshot(const std::string& html, const std::string& scratch,
                               const std::string& png, int width, int height,
                               const std::string& log) {
  const std::string profile = scratch + "/chromium-profile";
  std::filesystem::create_directories(profile);
  return run_command(
      "timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-background-networking "
      "--disable-component-update --disable-sync --no-first-run --user-data-dir=" +
      profile + " --screenshot=" + png + " --window-size=" + std::to_string(width) + "," +
      std::to_string(height) + " file://" + std::filesystem::absolute(html).string() + " > " + log +
      " 2>&1");
}

}  // namespace reyes::test
