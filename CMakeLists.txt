cmake_minimum_required(VERSION 3.25)
project(lookahead VERSION 0.1.0 DESCRIPTION "Planning with models: MPC, MCTS/MuZero, Dyna-Q" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LOOKAHEAD_WERROR "Treat warnings in project code as errors" ON)
option(LOOKAHEAD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LOOKAHEAD_BUILD_TESTS "Build the test suites" ON)
option(LOOKAHEAD_BUILD_BENCH "Build the benchmarks" ON)
option(LOOKAHEAD_BUILD_EXAMPLES "Build the example programs" ON)
option(LOOKAHEAD_BUILD_RL "Build the rl/ libraries (tabular, nn)" ON)
# The Python package: ON by default when Debian's interpreter, headers and
# pybind11 are found (python/CMakeLists.txt finds them; OFF skips the folder).
option(LOOKAHEAD_PYTHON "Build the Python package (pybind11) when its dependencies are found" ON)
option(LOOKAHEAD_MPI "Run cells across MPI ranks (dist/) when an MPI library is found" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(LookaheadNative)
include(LookaheadProject)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED)
# Ceres and NLopt serve solvers/; found here so the exported package config is
# checked against the same versions it will ask for.
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)

if(LOOKAHEAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")

add_subdirectory(dynamics)
add_subdirectory(solvers)
add_subdirectory(mpc)
if(LOOKAHEAD_BUILD_RL)
  add_subdirectory(rl)
endif()
add_subdirectory(lab)
add_subdirectory(dist)
if(LOOKAHEAD_PYTHON)
  add_subdirectory(python)
endif()
add_subdirectory(cli)

if(LOOKAHEAD_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(LOOKAHEAD_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
if(LOOKAHEAD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- install and export --------------------------------------------------
include(CMakePackageConfigHelpers)
install(EXPORT lookaheadTargets NAMESPACE lookahead:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lookahead)
configure_package_config_file(cmake/lookaheadConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/lookaheadConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lookahead)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/lookaheadConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/lookaheadConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/lookaheadConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lookahead)
