# A downstream robot program that uses an installed phri: find_package(phri) + phri::core.
cmake_minimum_required(VERSION 3.22)
project(phri_robot_node LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(phri REQUIRED)
add_executable(robot_node main.cc)
target_link_libraries(robot_node PRIVATE phri::core)
