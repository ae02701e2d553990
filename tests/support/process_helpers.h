// Running the `reyes` tool and headless Chromium from tests, and reading what they wrote.
#pragma once

#include <stdlib.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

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

// Runs headless Chromium (no network, a throwaway profile) with `args`. Chromium makes its
// singleton socket under $TMPDIR, and a socket path over the 108 bytes of sun_path makes it
// exit, so under a long TMPDIR it could not start: it gets a short folder of its own in /tmp,
// as its TMPDIR and for its profile, removed afterwards.
inline int run_chromium(const std::string& args) {
  std::string home = "/tmp/reyes-chromium.XXXXXX";
  if (!mkdtemp(home.data())) return -1;
  const int rc =
      run_command("TMPDIR=" + home +
                  " timeout 120 chromium --headless --no-sandbox --disable-gpu "
                  "--disable-background-networking --disable-component-update --disable-sync "
                  "--no-first-run --user-data-dir=" +
                  home + "/profile " + args);
  std::error_code ec;
  std::filesystem::remove_all(home, ec);
  return rc;
}

// Loads `html` in headless Chromium, writes the DOM after the page's scripts ran to `dom` and
// the browser's log (console messages included) to `log`. Returns chromium's exit status.
inline int chromium_dump_dom(const std::string& html, const std::string& dom,
                             const std::string& log) {
  return run_chromium("--enable-logging=stderr --v=0 --dump-dom file://" +
                      std::filesystem::absolute(html).string() + " > " + dom + " 2> " + log);
}

// Like chromium_dump_dom, but a screenshot of a `width` x `height` window to `png` (the log
// holds stdout and stderr).
inline int chromium_screenshot(const std::string& html, const std::string& png, int width,
                               int height, const std::string& log) {
  return run_chromium("--enable-logging=stderr --v=0 --screenshot=" + png + " --window-size=" +
                      std::to_string(width) + "," + std::to_string(height) + " file://" +
                      std::filesystem::absolute(html).string() + " > " + log + " 2>&1");
}

}  // namespace reyes::test
