# A downstream program that integrates the robot model through an installed phri (CVODES under
# phri::core), built by tests/install_test.sh: it must compile against the SUNDIALS headers phri
# was built with and link the same library.
cmake_minimum_required(VERSION 3.22)
project(phri_install_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
find_package(phri REQUIRED)
add_executable(simulate_robot main.cc)
target_link_libraries(simulate_robot PRIVATE phri::core)
