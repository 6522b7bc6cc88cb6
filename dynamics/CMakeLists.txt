lookahead_add_module(dynamics
  SOURCES
  src/environment.cpp
  src/discrete_dynamics.cpp
  src/linear_dynamics.cpp
  src/dynamics_environment.cpp
  src/pendulum.cpp
  src/cartpole.cpp
  src/frozen_lake.cpp
  src/maze.cpp
  src/continuous_dynamics.cpp
  src/cvode_dynamics.cpp
  src/registry.cpp
  src/csv.cpp
  src/statistics.cpp
  src/output_set.cpp
  src/rollout.cpp
  src/cpu.cpp
  src/config_file.cpp
  PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
)

# The start-up check of the SIMD build (LookaheadNative.cmake): its feature
# list, and the baseline instruction set for the file that checks it.
set(_features_inc "")
foreach(_f IN LISTS LOOKAHEAD_CPU_FEATURES)
  string(APPEND _features_inc "LOOKAHEAD_NEEDS(\"${_f}\")\n")
endforeach()
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/generated/lookahead_cpu_features.inc"
     CONTENT "${_features_inc}")
target_include_directories(lookahead_dynamics PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated")
set_source_files_properties(src/cpu.cpp PROPERTIES
  COMPILE_DEFINITIONS "LOOKAHEAD_SIMD_LEVEL=\"${LOOKAHEAD_SIMD_LEVEL}\""
  COMPILE_OPTIONS "$<$<BOOL:${LOOKAHEAD_MARCH_FLAGS}>:-march=x86-64>")
