# A separate project that uses an installed lookahead, as a user's would:
#   cmake -S examples/downstream -B build/downstream -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.25)
project(lookahead_downstream LANGUAGES CXX)
find_package(lookahead 0.1 REQUIRED)
add_executable(pendulum_rollout main.cpp)
target_link_libraries(pendulum_rollout PRIVATE lookahead::dynamics lookahead::mpc)
