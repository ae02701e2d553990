// The exit statuses of every `reyes` command: one table (printed by `reyes --help` and in the
// README). Verdicts (0-3) never share a code with a usage error or bad input (64 and up, after
// BSD's sysexits.h), so CI can tell a regression from a typo.
#pragma once

#include <string>

namespace reyes {

enum ExitCode : int {
  kExitOk = 0,             // success; verdict: pass
  kExitWarn = 1,           // verdict: warn (in tolerance but different, or not applicable)
  kExitFail = 2,           // verdict: fail (a regression)
  kExitNotComparable = 3,  // verdict: the inputs cannot be compared (sizes, channels differ)
  kExitUsage = 64,         // bad command line: unknown command or option, bad value, a setting
                           // the chosen backend does not honour
  kExitBadInput = 65,      // an input file is invalid: RIB error, corrupt or foreign dump or EXR
  kExitNoInput = 66,       // an input file is missing or unreadable
  kExitUnavailable = 69,   // the chosen backend is unavailable (no GPU in this build or machine)
  kExitInternal = 70,      // internal error (NaN in the image, a GPU failure): please report it
  kExitOutOfMemory = 71,   // out of memory or over a resource limit
  kExitCannotWrite = 73,   // an output cannot be written (an existing output is left untouched)
};

// The table as text, one code a line, for --help and the README.
std::string exit_code_table();

}  // namespace reyes
