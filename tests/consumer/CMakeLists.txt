# A downstream project, as a user writes it: find the installed package and use it.
cmake_minimum_required(VERSION 3.21)
project(trigrasp_consumer LANGUAGES CXX)
find_package(trigrasp 0.1 REQUIRED COMPONENTS quality io ik urdf)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE trigrasp::trigrasp trigrasp::quality trigrasp::io trigrasp::ik)
find_package(trigrasp 0.1 REQUIRED COMPONENTS icub_planner)
add_executable(plan_consumer plan.cpp)
target_link_libraries(plan_consumer PRIVATE trigrasp::icub_planner)
