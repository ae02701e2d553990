#include "reyes/compare/exit_codes.h"

namespace reyes {

std::string exit_code_table() {
  return "Exit status (every command):\n"
         "   0  success; verdict pass\n"
         "   1  verdict warn (differences within tolerance, or the check does not apply)\n"
         "   2  verdict fail (a regression)\n"
         "   3  verdict: the inputs cannot be compared (sizes or channels differ)\n"
         "  64  bad command line (unknown command or option, bad value, or a setting the\n"
         "      chosen backend does not honour)\n"
         "  65  invalid input file (RIB error, corrupt or foreign dump or EXR)\n"
         "  66  input file missing or unreadable\n"
         "  69  backend unavailable (no GPU in this build or on this machine)\n"
         "  70  internal error (NaN in the image, GPU failure): please report it\n"
         "  71  out of memory or over a resource limit\n"
         "  73  an output cannot be written (an existing output is left untouched)\n";
}

}  // namespace reyes
