# One small program per world and solver: the code a user copies first.
foreach(example pendulum_energy_swing cvode_pendulum)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE lookahead::dynamics)
  lookahead_project_options(${example})
endforeach()

# Pendulum swing-up by MPC, one program per solver family.
foreach(example pendulum_ilqr pendulum_ceres pendulum_ceres_multiple_shooting pendulum_nlopt
    pendulum_cem pendulum_mppi pendulum_random_shooting pendulum_learned_model)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE lookahead::mpc)
  lookahead_project_options(${example})
endforeach()

# Tabular planning on FrozenLake (rl/tabular).
if(TARGET lookahead::rl_tabular)
  foreach(example frozenlake_dyna frozenlake_prioritized_sweeping dyna_maze)
    add_executable(${example} ${example}.cpp)
    target_link_libraries(${example} PRIVATE lookahead::rl_tabular)
    lookahead_project_options(${example})
  endforeach()
endif()

# Tree search on CartPole over the true simulator (rl/search).
if(TARGET lookahead::rl_search)
  add_executable(cartpole_search cartpole_search.cpp)
  target_link_libraries(cartpole_search PRIVATE lookahead::rl_search)
  lookahead_project_options(cartpole_search)
endif()

# MuZero on CartPole (rl/muzero).
if(TARGET lookahead::rl_muzero)
  add_executable(cartpole_muzero cartpole_muzero.cpp)
  target_link_libraries(cartpole_muzero PRIVATE lookahead::rl_muzero)
  lookahead_project_options(cartpole_muzero)
endif()
