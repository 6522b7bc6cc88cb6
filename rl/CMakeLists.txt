# rl/: learning agents, one library per part (each with its own tests).
add_subdirectory(tabular)
add_subdirectory(nn)
add_subdirectory(search)
add_subdirectory(muzero)
