# Google Benchmark programs. Speed figures come from here, never from timed tests.
add_executable(bench_dynamics bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE lookahead::dynamics benchmark::benchmark)
lookahead_project_options(bench_dynamics)
add_executable(bench_mpc bench_mpc.cpp)
target_link_libraries(bench_mpc PRIVATE lookahead::mpc benchmark::benchmark)
lookahead_project_options(bench_mpc)
