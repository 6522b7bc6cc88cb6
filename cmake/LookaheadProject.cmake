# lookahead_project_options(<target>): warnings (as errors unless
# LOOKAHEAD_WERROR is OFF) and exact floating point for project code only.
# -ffp-contract=off keeps a*b+c from being fused, so the Gymnasium worlds stay
# bit-identical to the Python reference on every CPU (also in the SIMD build:
# LOOKAHEAD_MARCH_FLAGS, see LookaheadNative.cmake).
function(lookahead_project_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -ffp-contract=off
                         ${LOOKAHEAD_MARCH_FLAGS})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12 reports std::string concatenation inside libstdc++ as -Wrestrict
    # (GCC bug 105651, fixed in 13); the warning is about the library, not us.
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(LOOKAHEAD_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# lookahead_add_module(<name> SOURCES <files...> [PUBLIC <deps...>] [PRIVATE <deps...>])
# One library module: target lookahead_<name>, ALIAS lookahead::<name>,
# headers in include/ (installed), project warnings, installed and exported
# with the package.
function(lookahead_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target lookahead_${name})
  add_library(${target} ${M_SOURCES})
  add_library(lookahead::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${M_PUBLIC} PRIVATE ${M_PRIVATE})
  target_compile_features(${target} PUBLIC cxx_std_20)
  # The SIMD flags are part of the interface: Eigen's alignment (and so its
  # allocator) changes with AVX, so every user's code must share them.
  target_compile_options(${target} PUBLIC ${LOOKAHEAD_MARCH_FLAGS})
  lookahead_project_options(${target})
  install(TARGETS ${target} EXPORT lookaheadTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
