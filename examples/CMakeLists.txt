# One small program per world and solver: the code a user copies first.
foreach(example pendulum_energy_swing cvode_pendulum)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE lookahead::dynamics)
  lookahead_project_options(${example})
endforeach()
