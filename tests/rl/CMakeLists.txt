add_subdirectory(tabular)
add_subdirectory(nn)
