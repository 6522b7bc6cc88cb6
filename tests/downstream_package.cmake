# Installs the built project into a temporary prefix, configures and builds
# examples/downstream against it with find_package(lookahead), and runs it.
# Arguments: BUILD_DIR, SOURCE_DIR, WORK_DIR, CONFIG.
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run("install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}" --config "${CONFIG}")
if(NOT EXISTS "${prefix}/lib/cmake/lookahead/lookaheadConfigVersion.cmake")
  message(FATAL_ERROR "no lookaheadConfigVersion.cmake under ${prefix}/lib/cmake/lookahead")
endif()
run("configure" ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build"
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}")
run("build" ${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run("run" "${WORK_DIR}/build/pendulum_rollout")
if(NOT last_output MATCHES "downstream: Pendulum-v1 200 steps.*iLQR MPC total reward -412.3")
  message(FATAL_ERROR "unexpected output: ${last_output}")
endif()
message(STATUS "${last_output}")
