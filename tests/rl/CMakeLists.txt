add_subdirectory(tabular)
add_subdirectory(nn)
add_subdirectory(search)
add_subdirectory(muzero)
