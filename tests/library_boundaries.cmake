cmake_minimum_required(VERSION 3.25)
# The library modules know nothing of the lab: no file of dynamics/ solvers/
# mpc/ rl/ includes a lab header or speaks of the homework's questions,
# claims, findings, verdicts or profiles (they belong to lab/).
# Run: cmake -DSOURCE_DIR=<repo> -P library_boundaries.cmake
set(pattern "[^\n]*(homework|question|claim|finding|verdict|profile|#include <lookahead/lab/)[^\n]*")
set(bad "")
foreach(module dynamics solvers mpc rl)
  file(GLOB_RECURSE files "${SOURCE_DIR}/${module}/*.hpp" "${SOURCE_DIR}/${module}/*.cpp"
    "${SOURCE_DIR}/${module}/CMakeLists.txt")
  foreach(f IN LISTS files)
    file(READ "${f}" text)
    string(TOLOWER "${text}" text)
    string(REGEX MATCHALL "${pattern}" hits "${text}")
    if(hits)
      file(RELATIVE_PATH rel "${SOURCE_DIR}" "${f}")
      list(LENGTH hits n)
      string(REGEX MATCH "${pattern}" first "${text}")
      string(APPEND bad "  ${rel} (${n} lines), first: ${first}\n")
    endif()
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "library files that speak of the lab (move it to lab/ or reword):\n${bad}")
endif()
message(STATUS "dynamics/ solvers/ mpc/ rl/ speak of themselves only")
