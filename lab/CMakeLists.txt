# lab/: the homework answered by measurement — the experiment framework, the
# questions and their claims (lookahead_lab), and one file per experiment
# under src/<family>/ (lookahead_lab_<family>). Built for the program and
# the tests; not installed: the library modules know nothing of it.
#
# Each experiment registers its spec at static initialisation, so consumers
# link the family archives whole: target lookahead::lab_all.
add_library(lookahead_lab STATIC src/experiment.cpp src/cells.cpp src/questions.cpp)
add_library(lookahead::lab ALIAS lookahead_lab)
target_include_directories(lookahead_lab PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lookahead_lab PUBLIC lookahead::dynamics)
lookahead_project_options(lookahead_lab)

add_library(lookahead_lab_all INTERFACE)
add_library(lookahead::lab_all ALIAS lookahead_lab_all)
target_link_libraries(lookahead_lab_all INTERFACE lookahead::lab)

# lab_family(<family> <libraries it measures...>): the family's experiments,
# every .cpp of src/<family>/, with the family's shared helpers
# (src/<family>/common.hpp) on the include path as "common.hpp".
function(lab_family family)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/${family}/*.cpp")
  if(NOT sources)
    return()
  endif()
  set(target lookahead_lab_${family})
  add_library(${target} STATIC ${sources})
  add_library(lookahead::lab_${family} ALIAS ${target})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/${family})
  target_link_libraries(${target} PUBLIC lookahead::lab ${ARGN})
  lookahead_project_options(${target})
  target_link_libraries(lookahead_lab_all INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,${target}>")
endfunction()

# A family is built when it is in LOOKAHEAD_LAB_FAMILIES and the libraries
# it measures are: mpc always, the rl families with LOOKAHEAD_BUILD_RL.
set(LOOKAHEAD_LAB_FAMILIES "mpc;dyna;search;muzero" CACHE STRING
  "The lab's experiment families to build (a subset of mpc;dyna;search;muzero)")
foreach(family IN LISTS LOOKAHEAD_LAB_FAMILIES)
  if(NOT family MATCHES "^(mpc|dyna|search|muzero)$")
    message(FATAL_ERROR "LOOKAHEAD_LAB_FAMILIES: '${family}' is not a family (valid: mpc;dyna;search;muzero)")
  endif()
endforeach()
set(lab_needs_mpc lookahead::mpc)
set(lab_needs_dyna lookahead::rl_tabular)
set(lab_needs_search lookahead::rl_search lookahead::mpc)
set(lab_needs_muzero lookahead::rl_muzero lookahead::rl_tabular)
foreach(family IN LISTS LOOKAHEAD_LAB_FAMILIES)
  set(have TRUE)
  foreach(dep IN LISTS lab_needs_${family})
    if(NOT TARGET ${dep})
      set(have FALSE)
    endif()
  endforeach()
  if(have)
    lab_family(${family} ${lab_needs_${family}})
  endif()
endforeach()

# The report (lookahead/lab/report.hpp): the plan, running it on jobs (or on
# remote workers the program brings: MPI ranks), the document in Markdown,
# HTML and LaTeX, summary.json, the experiments' CSV files and gnuplot
# figures, installing it in place. Shared by `lookahead report` /
# `lookahead experiment` (cli/) and the Python package's lookahead.report();
# it knows no MPI and no command line.
find_package(nlohmann_json REQUIRED)
file(GLOB lab_report_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/report/*.cpp")
add_library(lookahead_lab_report STATIC ${lab_report_sources})
add_library(lookahead::lab_report ALIAS lookahead_lab_report)
target_link_libraries(lookahead_lab_report PUBLIC lookahead::lab nlohmann_json::nlohmann_json)
target_compile_definitions(lookahead_lab_report PRIVATE LOOKAHEAD_VERSION="${PROJECT_VERSION}")
lookahead_project_options(lookahead_lab_report)
