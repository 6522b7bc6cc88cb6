// Before anything else runs (static initialisers included): a SIMD build
// (LOOKAHEAD_NATIVE) on a CPU without its instructions stops here with a
// clear line instead of an illegal-instruction crash. Compiled with the
// baseline -march (cli/CMakeLists.txt).
#include <cstdio>
#include <string>

#include <lookahead/dynamics/cpu.hpp>

#include <unistd.h>

namespace {

__attribute__((constructor(101))) void check_cpu() {
  const std::string missing = lookahead::missing_cpu_features();
  if (missing.empty()) return;
  std::fprintf(stderr,
               "lookahead: error: this program was built for %s (LOOKAHEAD_NATIVE) but this CPU "
               "lacks %s; rebuild with -DLOOKAHEAD_NATIVE=OFF\n",
               lookahead::simd_build(), missing.c_str());
  _exit(2);
}

}  // namespace
