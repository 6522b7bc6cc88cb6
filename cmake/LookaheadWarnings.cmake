# lookahead_project_options(<target>): warnings (as errors unless
# LOOKAHEAD_WERROR is OFF) and exact floating point for project code only.
# -ffp-contract=off keeps a*b+c from being fused, so the Gymnasium worlds stay
# bit-identical to the Python reference on every CPU.
function(lookahead_project_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -ffp-contract=off)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12 reports std::string concatenation inside libstdc++ as -Wrestrict
    # (GCC bug 105651, fixed in 13); the warning is about the library, not us.
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(LOOKAHEAD_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
