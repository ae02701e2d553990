// What every report writer needs: text escaped for HTML, and a file written whole or not at
// all (to a temporary beside it, then renamed), so an interrupted run never leaves half a
// report or half a cached result that a rerun would trust.
#pragma once

#include <stdexcept>
#include <string>

namespace reyes {

std::string html_escape(const std::string& text);  // & < > "

// An output that cannot be written (the commands exit 73 for it).
struct ReportWriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws ReportWriteError naming the file when it cannot be written.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace reyes
