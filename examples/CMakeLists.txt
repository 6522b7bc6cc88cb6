# One small program per world and solver: the code a user copies first.
foreach(example pendulum_energy_swing cvode_pendulum)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE lookahead::dynamics)
  lookahead_project_options(${example})
endforeach()

# Pendulum swing-up by MPC, one program per solver family.
foreach(example pendulum_ilqr pendulum_ceres pendulum_nlopt pendulum_cem pendulum_mppi
    pendulum_learned_model)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE lookahead::mpc)
  lookahead_project_options(${example})
endforeach()

# Tabular planning on FrozenLake (rl/tabular).
if(TARGET lookahead::rl_tabular)
  add_executable(frozenlake_dyna frozenlake_dyna.cpp)
  target_link_libraries(frozenlake_dyna PRIVATE lookahead::rl_tabular)
  lookahead_project_options(frozenlake_dyna)
endif()
