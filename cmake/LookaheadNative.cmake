# LOOKAHEAD_NATIVE: the SIMD build.
#   OFF        portable x86-64 (SSE2), the default; the documented numbers
#   x86-64-v3  -march=x86-64-v3 (AVX2, FMA, BMI2), ON means this
#   native     -march=native (whatever this CPU has, e.g. AVX-512)
# Configure refuses a level this CPU cannot run (a program built with the
# flags checks the CPU); the program and the Python module check again at
# start-up, so a binary copied to an older CPU says so instead of dying of an
# illegal instruction. Sets LOOKAHEAD_MARCH_FLAGS and LOOKAHEAD_CPU_FEATURES
# (the instruction sets the flags enable, as __builtin_cpu_supports names).
set(LOOKAHEAD_NATIVE OFF CACHE STRING "SIMD build: OFF (portable), x86-64-v3 (ON) or native")
set_property(CACHE LOOKAHEAD_NATIVE PROPERTY STRINGS OFF x86-64-v3 native)

string(TOLOWER "${LOOKAHEAD_NATIVE}" _native)
if(_native MATCHES "^(off|0|false|no)$")
  set(LOOKAHEAD_MARCH_FLAGS "")
  set(LOOKAHEAD_SIMD_LEVEL "portable")
elseif(_native MATCHES "^(on|1|true|yes|x86-64-v3)$")
  set(LOOKAHEAD_MARCH_FLAGS -march=x86-64-v3)
  set(LOOKAHEAD_SIMD_LEVEL "x86-64-v3")
elseif(_native STREQUAL "native")
  set(LOOKAHEAD_MARCH_FLAGS -march=native)
  set(LOOKAHEAD_SIMD_LEVEL "native")
else()
  message(FATAL_ERROR "LOOKAHEAD_NATIVE = '${LOOKAHEAD_NATIVE}' (known: OFF, x86-64-v3, ON, native)")
endif()

set(LOOKAHEAD_CPU_FEATURES "")
if(LOOKAHEAD_MARCH_FLAGS)
  if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
    message(FATAL_ERROR "LOOKAHEAD_NATIVE = '${LOOKAHEAD_NATIVE}' is for x86-64; this is "
                        "${CMAKE_SYSTEM_PROCESSOR} (configure with -DLOOKAHEAD_NATIVE=OFF)")
  endif()
  # Which instruction sets the flags switch on: the compiler's own macros.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} ${LOOKAHEAD_MARCH_FLAGS} -dM -E -x c++ /dev/null
                  OUTPUT_VARIABLE _macros RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "LOOKAHEAD_NATIVE: ${CMAKE_CXX_COMPILER} rejects ${LOOKAHEAD_MARCH_FLAGS}")
  endif()
  foreach(_pair SSSE3:ssse3 SSE4_1:sse4.1 SSE4_2:sse4.2 POPCNT:popcnt AVX:avx AVX2:avx2 FMA:fma
                BMI:bmi BMI2:bmi2 AVX512F:avx512f AVX512VL:avx512vl AVX512BW:avx512bw
                AVX512DQ:avx512dq)
    string(REPLACE ":" ";" _kv "${_pair}")
    list(GET _kv 0 _macro)
    list(GET _kv 1 _name)
    if(_macros MATCHES "#define __${_macro}__ 1")
      list(APPEND LOOKAHEAD_CPU_FEATURES ${_name})
    endif()
  endforeach()
  # This CPU must run what the flags emit.
  set(_probe "${CMAKE_BINARY_DIR}/lookahead_cpu_probe.cpp")
  set(_checks "")
  foreach(_f IN LISTS LOOKAHEAD_CPU_FEATURES)
    string(APPEND _checks "  if (!__builtin_cpu_supports(\"${_f}\")) { std::printf(\"${_f} \"); ok = 0; }\n")
  endforeach()
  file(WRITE "${_probe}" "#include <cstdio>\nint main() {\n  __builtin_cpu_init();\n  int ok = 1;\n${_checks}  return ok ? 0 : 1;\n}\n")
  try_run(_run_rc _compile_ok "${CMAKE_BINARY_DIR}/lookahead_cpu_probe" "${_probe}"
          RUN_OUTPUT_VARIABLE _missing)
  if(NOT _compile_ok)
    message(FATAL_ERROR "LOOKAHEAD_NATIVE: could not build the CPU probe")
  endif()
  if(NOT _run_rc EQUAL 0)
    message(FATAL_ERROR "LOOKAHEAD_NATIVE = '${LOOKAHEAD_NATIVE}': this CPU lacks ${_missing}"
                        "(configure with -DLOOKAHEAD_NATIVE=OFF)")
  endif()
  message(STATUS "lookahead: SIMD build ${LOOKAHEAD_MARCH_FLAGS} (${LOOKAHEAD_CPU_FEATURES})")
endif()
