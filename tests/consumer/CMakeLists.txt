# A project outside tricept that uses the installed package: a controller that links only the
# kinematics (Eigen, no Ceres), and an analysis tool that links the compiled library.
cmake_minimum_required(VERSION 3.20)
project(tricept_consumer LANGUAGES CXX)
find_package(tricept 0.1 REQUIRED)
add_executable(controller controller.cpp)
target_link_libraries(controller PRIVATE tricept::kinematics)
add_executable(analysis analysis.cpp)
target_link_libraries(analysis PRIVATE tricept::compiled)
