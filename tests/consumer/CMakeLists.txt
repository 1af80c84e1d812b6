# A project of a user's that finds the installed uafusion package (tests/consumer/run.sh builds it
# against a temporary install prefix).
cmake_minimum_required(VERSION 3.18)
project(uafusion_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(uafusion 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE uafusion::core)
