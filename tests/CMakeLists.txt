find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework)

set(LOOKAHEAD_REFERENCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data/reference")
set(LOOKAHEAD_TESTS_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# lookahead_add_test(<name> SOURCES <files...> LIBS <targets...> [LABELS <labels...>])
# One Boost.Test executable per suite; labels default to "unit". Suites that
# learn for a long time carry the label "slow" so the sanitizer run can skip them.
function(lookahead_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  add_executable(${name} ${T_SOURCES} ${LOOKAHEAD_TESTS_DIR}/test_main.cpp)
  target_link_libraries(${name} PRIVATE ${T_LIBS} Boost::unit_test_framework)
  target_compile_definitions(${name} PRIVATE BOOST_TEST_DYN_LINK
    LOOKAHEAD_REFERENCE_DIR="${LOOKAHEAD_REFERENCE_DIR}")
  lookahead_project_options(${name})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
endfunction()

lookahead_add_test(test_dynamics
  SOURCES
    dynamics/test_pendulum.cpp
    dynamics/test_cartpole.cpp
    dynamics/test_environment.cpp
    dynamics/test_csv.cpp
    dynamics/test_maze.cpp
    dynamics/test_statistics.cpp
    dynamics/test_output_set.cpp
    dynamics/test_parallel.cpp
  LIBS lookahead::dynamics)
lookahead_add_test(test_frozen_lake SOURCES dynamics/test_frozen_lake.cpp LIBS lookahead::dynamics)
lookahead_add_test(test_cvode SOURCES dynamics/test_cvode.cpp LIBS lookahead::dynamics)

lookahead_add_test(test_solvers
  SOURCES solvers/test_shooting_problem.cpp solvers/test_box_qp.cpp solvers/test_box_ilqr.cpp
    solvers/test_box_ilqr_fixed.cpp solvers/test_value_function.cpp solvers/test_pendulum_value_targets.cpp
  LIBS lookahead::solvers)
lookahead_add_test(test_nlopt_shooting SOURCES solvers/test_nlopt_shooting.cpp LIBS lookahead::solvers)
lookahead_add_test(test_mpc
  SOURCES mpc/test_mpc.cpp mpc/test_learned_model.cpp mpc/test_mpc_fixed_size.cpp
  LIBS lookahead::mpc)
lookahead_add_test(test_sampling SOURCES solvers/test_sampling.cpp LIBS lookahead::solvers)
lookahead_add_test(test_ceres_shooting SOURCES solvers/test_ceres_shooting.cpp LIBS lookahead::solvers)
lookahead_add_test(test_tabular_dp SOURCES solvers/test_tabular_dp.cpp LIBS lookahead::solvers)

if(LOOKAHEAD_BUILD_RL)
  add_subdirectory(rl)
endif()
add_subdirectory(lab)

# No library module includes the lab or speaks of the homework's questions,
# claims, findings, verdicts or profiles.
add_test(NAME library_boundaries
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/library_boundaries.cmake)
set_tests_properties(library_boundaries PROPERTIES LABELS unit)

# The CLI reproduces every reference trajectory from the command line.
lookahead_add_test(test_cli_rollout SOURCES cli/test_cli_rollout.cpp LIBS lookahead::dynamics
  LABELS integration)
set_tests_properties(test_cli_rollout PROPERTIES
  ENVIRONMENT "LOOKAHEAD_CLI=$<TARGET_FILE:lookahead>;LOOKAHEAD_TMP=${CMAKE_CURRENT_BINARY_DIR}/cli_tmp")

# `lookahead dyna` and the Dyna-Q experiments (rl/tabular).
if(TARGET lookahead::rl_tabular)
  find_package(nlohmann_json REQUIRED)
  lookahead_add_test(test_cli_dyna SOURCES cli/test_cli_dyna.cpp
    LIBS lookahead::dynamics nlohmann_json::nlohmann_json LABELS integration)
  set_tests_properties(test_cli_dyna PROPERTIES
    ENVIRONMENT "LOOKAHEAD_CLI=$<TARGET_FILE:lookahead>;LOOKAHEAD_TMP=${CMAKE_CURRENT_BINARY_DIR}/cli_tmp")
endif()

if(TARGET lookahead::rl_search)
  lookahead_add_test(test_cli_search SOURCES cli/test_cli_search.cpp LIBS lookahead::dynamics
    LABELS integration)
  set_tests_properties(test_cli_search PROPERTIES
    ENVIRONMENT "LOOKAHEAD_CLI=$<TARGET_FILE:lookahead>;LOOKAHEAD_TMP=${CMAKE_CURRENT_BINARY_DIR}/cli_tmp")
endif()

if(TARGET lookahead::rl_muzero)
  find_package(nlohmann_json REQUIRED)
  lookahead_add_test(test_cli_muzero SOURCES cli/test_cli_muzero.cpp
    LIBS lookahead::dynamics nlohmann_json::nlohmann_json LABELS integration)
  set_tests_properties(test_cli_muzero PROPERTIES
    ENVIRONMENT "LOOKAHEAD_CLI=$<TARGET_FILE:lookahead>;LOOKAHEAD_TMP=${CMAKE_CURRENT_BINARY_DIR}/cli_tmp")
endif()

# Install into a temporary prefix, build examples/downstream against it, run it.
add_test(NAME downstream_package
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_SOURCE_DIR}/examples/downstream
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/downstream
    -DCONFIG=$<CONFIG>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/downstream_package.cmake)
set_tests_properties(downstream_package PROPERTIES LABELS integration TIMEOUT 600)

# Every example runs as a test that checks its result.
include(examples.cmake)

# Hostile input: every class of bad flag, file and output target, each case
# asserting the exit code, the one-line message and the files that must
# survive (tests/cli/test_hostile_*.cpp, one suite).
file(GLOB hostile_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/test_hostile_*.cpp")
if(hostile_sources)
  find_package(nlohmann_json REQUIRED)
  lookahead_add_test(test_cli_hostile SOURCES ${hostile_sources}
    LIBS lookahead::dynamics nlohmann_json::nlohmann_json LABELS integration)
  set_tests_properties(test_cli_hostile PROPERTIES TIMEOUT 300
    ENVIRONMENT "LOOKAHEAD_CLI=$<TARGET_FILE:lookahead>;LOOKAHEAD_TMP=${CMAKE_CURRENT_BINARY_DIR}/cli_tmp;LOOKAHEAD_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()

# The CLI's config reader and report renderers (unit), and `lookahead report`
# end to end on the tiny profile (integration).
lookahead_add_test(test_cli_support SOURCES cli/test_config.cpp LIBS lookahead_cli_support)
find_package(nlohmann_json REQUIRED)
lookahead_add_test(test_cli_report SOURCES cli/test_cli_report.cpp
  LIBS lookahead::lab nlohmann_json::nlohmann_json LABELS integration)
set_tests_properties(test_cli_report PROPERTIES TIMEOUT 900
  ENVIRONMENT "LOOKAHEAD_CLI=$<TARGET_FILE:lookahead>;LOOKAHEAD_TMP=${CMAKE_CURRENT_BINARY_DIR}/cli_tmp;LOOKAHEAD_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
lookahead_add_test(test_cli_sweep SOURCES cli/test_cli_sweep.cpp
  LIBS lookahead::dynamics nlohmann_json::nlohmann_json LABELS integration)
set_tests_properties(test_cli_sweep PROPERTIES TIMEOUT 600
  ENVIRONMENT "LOOKAHEAD_CLI=$<TARGET_FILE:lookahead>;LOOKAHEAD_TMP=${CMAKE_CURRENT_BINARY_DIR}/cli_tmp")
# The report on two MPI ranks equals the single-process one (dist/; only
# when the build has MPI). Root may run mpirun only with OpenMPI's consent.
if(LOOKAHEAD_HAVE_MPI AND MPIEXEC_EXECUTABLE)
  lookahead_add_test(test_cli_mpi SOURCES cli/test_cli_mpi.cpp LIBS lookahead::dynamics
    LABELS integration)
  set_tests_properties(test_cli_mpi PROPERTIES TIMEOUT 600
    ENVIRONMENT "LOOKAHEAD_CLI=$<TARGET_FILE:lookahead>;LOOKAHEAD_MPIEXEC=${MPIEXEC_EXECUTABLE};LOOKAHEAD_TMP=${CMAKE_CURRENT_BINARY_DIR}/cli_tmp;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()
# The HTML report in a real browser (Debian's chromium, headless; scripts/setup
# installs it, and the test fails without it): figures decode, nothing is
# wider than a 1280 px viewport, the claims table and the contents are there.
# Keeps a screenshot: cli_tmp/report_browser/index.png in this directory.
lookahead_add_test(test_report_browser SOURCES cli/test_report_browser.cpp
  LIBS lookahead::dynamics nlohmann_json::nlohmann_json LABELS integration)
set_tests_properties(test_report_browser PROPERTIES TIMEOUT 600
  ENVIRONMENT "LOOKAHEAD_CLI=$<TARGET_FILE:lookahead>;LOOKAHEAD_TMP=${CMAKE_CURRENT_BINARY_DIR}/cli_tmp;LOOKAHEAD_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
# `lookahead experiment` with --set and --list-params, and every key of the
# shipped report config.
lookahead_add_test(test_cli_experiment SOURCES cli/test_cli_experiment.cpp
  LIBS lookahead::dynamics LABELS integration)
set_tests_properties(test_cli_experiment PROPERTIES TIMEOUT 600
  ENVIRONMENT "LOOKAHEAD_CLI=$<TARGET_FILE:lookahead>;LOOKAHEAD_TMP=${CMAKE_CURRENT_BINARY_DIR}/cli_tmp;LOOKAHEAD_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
