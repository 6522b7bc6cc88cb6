# The Python package `lookahead`: the pybind11 extension `lookahead._lookahead`
# (src/, one file per area) and the package's Python code (lookahead/), laid
# out together in <build>/python/lookahead so that
# PYTHONPATH=<build>/python python3 -c "import lookahead" works from the build
# tree, and installed with `cmake --install`.

# Debian's interpreter by default: a version manager's python3 earlier on PATH
# has neither numpy nor the headers this build was checked with.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the lookahead package")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "lookahead: Python package skipped (needs python3-dev and pybind11-dev; scripts/setup installs them)")
  return()
endif()
message(STATUS "lookahead: Python package for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

# The extension is a shared object that links the static library modules.
set_target_properties(lookahead_dynamics lookahead_solvers lookahead_mpc PROPERTIES
  POSITION_INDEPENDENT_CODE ON)

set(LOOKAHEAD_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/python/lookahead")
set(LOOKAHEAD_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
  "Where `cmake --install` puts the lookahead package, relative to the prefix (Debian's layout)")

pybind11_add_module(lookahead_python MODULE
  src/module.cpp
  src/convert.cpp
  src/errors.cpp
  src/mpc.cpp
  src/solvers.cpp
  src/worlds.cpp)
set_target_properties(lookahead_python PROPERTIES
  OUTPUT_NAME _lookahead
  LIBRARY_OUTPUT_DIRECTORY "${LOOKAHEAD_PYTHON_PACKAGE_DIR}")
target_link_libraries(lookahead_python PRIVATE lookahead::dynamics lookahead::mpc)
# The Dyna family (lookahead.dyna) when rl/tabular is built.
if(TARGET lookahead_rl_tabular)
  set_target_properties(lookahead_rl_tabular PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(lookahead_python PRIVATE src/dyna.cpp)
  target_link_libraries(lookahead_python PRIVATE lookahead::rl_tabular)
  target_compile_definitions(lookahead_python PRIVATE LOOKAHEAD_HAVE_RL_TABULAR)
endif()
# Tree search over the true simulator (lookahead.search) and MuZero
# (lookahead.muzero) when rl/search and rl/muzero are built.
if(TARGET lookahead_rl_search)
  set_target_properties(lookahead_rl_search lookahead_solvers PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(lookahead_python PRIVATE src/search.cpp)
  target_link_libraries(lookahead_python PRIVATE lookahead::rl_search)
  target_compile_definitions(lookahead_python PRIVATE LOOKAHEAD_HAVE_RL_SEARCH)
endif()
if(TARGET lookahead_rl_muzero)
  set_target_properties(lookahead_rl_muzero lookahead_rl_nn PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(lookahead_python PRIVATE src/muzero.cpp)
  target_link_libraries(lookahead_python PRIVATE lookahead::rl_muzero)
  target_compile_definitions(lookahead_python PRIVATE LOOKAHEAD_HAVE_RL_MUZERO)
endif()
# The lab (lookahead.experiment, lookahead.report): every experiment family
# of this build, the libraries they measure, and the lab's report (not the
# program: the report's machinery is a library of lab/).
if(TARGET lookahead_lab_all)
  foreach(lib lookahead_lab lookahead_lab_report lookahead_lab_mpc lookahead_lab_dyna lookahead_lab_search
      lookahead_lab_muzero lookahead_rl_nn lookahead_rl_search lookahead_rl_muzero)
    if(TARGET ${lib})
      set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    endif()
  endforeach()
  target_sources(lookahead_python PRIVATE src/lab.cpp)
  target_link_libraries(lookahead_python PRIVATE lookahead::lab_all lookahead::lab_report)
  target_compile_definitions(lookahead_python PRIVATE LOOKAHEAD_HAVE_LAB
    LOOKAHEAD_VERSION="${PROJECT_VERSION}")
endif()
lookahead_project_options(lookahead_python)

# The package's Python files are copied next to the extension on every build
# (copy_if_different keeps unchanged files untouched).
file(GLOB LOOKAHEAD_PYTHON_FILES CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/lookahead/*.py"
  "${CMAKE_CURRENT_SOURCE_DIR}/lookahead/*.pyi"
  "${CMAKE_CURRENT_SOURCE_DIR}/lookahead/py.typed")
set(copied "")
foreach(file ${LOOKAHEAD_PYTHON_FILES})
  get_filename_component(name "${file}" NAME)
  add_custom_command(OUTPUT "${LOOKAHEAD_PYTHON_PACKAGE_DIR}/${name}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${file}" "${LOOKAHEAD_PYTHON_PACKAGE_DIR}/${name}"
    DEPENDS "${file}" VERBATIM)
  list(APPEND copied "${LOOKAHEAD_PYTHON_PACKAGE_DIR}/${name}")
endforeach()
add_custom_target(lookahead_python_files ALL DEPENDS ${copied})
add_dependencies(lookahead_python lookahead_python_files)
# One name for "the whole package": `cmake --build … --target python`.
add_custom_target(python DEPENDS lookahead_python lookahead_python_files)

install(TARGETS lookahead_python LIBRARY DESTINATION "${LOOKAHEAD_PYTHON_INSTALL_DIR}/lookahead" COMPONENT python)
install(FILES ${LOOKAHEAD_PYTHON_FILES} DESTINATION "${LOOKAHEAD_PYTHON_INSTALL_DIR}/lookahead" COMPONENT python)

if(LOOKAHEAD_BUILD_TESTS)
  # This folder is added before the top level calls enable_testing().
  enable_testing()
  add_test(NAME python_package
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(python_package PROPERTIES LABELS integration
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;LOOKAHEAD_CLI=$<TARGET_FILE:lookahead>;LOOKAHEAD_REFERENCE_DIR=${CMAKE_SOURCE_DIR}/tests/data/reference;PYTHONDONTWRITEBYTECODE=1")
  add_test(NAME python_package_install
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install_check
      -DPYTHON=${Python3_EXECUTABLE} -DPACKAGE_DIR=${LOOKAHEAD_PYTHON_INSTALL_DIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
  set_tests_properties(python_package_install PROPERTIES LABELS integration)
endif()
