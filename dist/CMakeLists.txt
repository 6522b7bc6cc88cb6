# dist/: running cells across MPI ranks (OpenMPI). Optional: with
# LOOKAHEAD_MPI off, or without an MPI library, the module builds without MPI
# and every process is rank 0 of 1. Nothing below it knows MPI; it is not
# installed (the program and the tests use it).
add_library(lookahead_dist STATIC src/ranks.cpp)
add_library(lookahead::dist ALIAS lookahead_dist)
target_include_directories(lookahead_dist PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lookahead_dist PUBLIC lookahead::dynamics)
lookahead_project_options(lookahead_dist)
if(LOOKAHEAD_MPI)
  # MPI's C API from C++ (the project enables no C compiler); the
  # deprecated C++ bindings are not used.
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    target_link_libraries(lookahead_dist PRIVATE MPI::MPI_CXX)
    target_compile_definitions(lookahead_dist PRIVATE LOOKAHEAD_HAVE_MPI)
    message(STATUS "lookahead: MPI ${MPI_CXX_VERSION}")
    set(LOOKAHEAD_HAVE_MPI ON PARENT_SCOPE)
  else()
    message(STATUS "lookahead: no MPI found; dist/ runs single-process (install libopenmpi-dev)")
  endif()
endif()
