# A project outside tricept that uses the installed package.
cmake_minimum_required(VERSION 3.20)
project(tricept_consumer LANGUAGES CXX)
find_package(tricept 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tricept::tricept)
