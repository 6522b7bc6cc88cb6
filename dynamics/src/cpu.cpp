// Compiled with the baseline -march (CMake sets it on this file), so nothing
// here needs the instructions it checks for.
#include <lookahead/dynamics/cpu.hpp>

namespace lookahead {

const char* simd_build() {
  return LOOKAHEAD_SIMD_LEVEL;
}

std::string missing_cpu_features() {
  std::string missing;
#if defined(__x86_64__)
  __builtin_cpu_init();
#define LOOKAHEAD_NEEDS(feature)                                       \
  if (!__builtin_cpu_supports(feature)) {                              \
    missing += missing.empty() ? feature : std::string(" ") + feature; \
  }
#include "lookahead_cpu_features.inc"
#undef LOOKAHEAD_NEEDS
#endif
  return missing;
}

}  // namespace lookahead
