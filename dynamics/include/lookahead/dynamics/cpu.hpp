#pragma once
/// \file
/// The SIMD build (CMake option LOOKAHEAD_NATIVE) and whether this CPU can
/// run it. Compiled without the SIMD flags, so it is safe to call first.

#include <string>

namespace lookahead {

/// "portable" (the default build), "x86-64-v3" or "native".
const char* simd_build();
/// The instruction sets this build was compiled for that the running CPU
/// lacks, space-separated (e.g. "avx2 fma"); empty when it can run them,
/// always in the portable build.
std::string missing_cpu_features();

}  // namespace lookahead
