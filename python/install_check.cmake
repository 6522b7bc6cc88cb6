# Installs the python component into a scratch prefix and imports it from
# there (run by CTest as python_package_install, outside the build tree).
# -DBUILD_DIR=<build> -DPREFIX=<scratch> -DPYTHON=<interpreter> -DPACKAGE_DIR=<relative dir>
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${PREFIX}" --component python
  RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install --component python failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${PREFIX}/${PACKAGE_DIR}"
  ${PYTHON} -c "import lookahead; assert lookahead.__file__.startswith('${PREFIX}'), lookahead.__file__; e = lookahead.make('Pendulum-v1'); e.reset(seed=0); print(e.step([0.0])[1])"
  WORKING_DIRECTORY "${PREFIX}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "import from ${PREFIX} failed: ${err}")
endif()
message(STATUS "imported from ${PREFIX}: first reward ${out}")
