cmake_minimum_required(VERSION 3.20)
project(tricept VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Kinematics and positioning uncertainty of Tricept-type parallel kinematic machines")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TRICEPT_BUILD_CLI "Build the tricept-unc command-line tool" ON)
option(TRICEPT_BUILD_TESTS "Build the tests" ON)
option(TRICEPT_BUILD_BENCH "Build the benchmarks (Google Benchmark)" ON)
option(TRICEPT_BUILD_FUZZERS "Build the libFuzzer targets (clang)" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(Threads REQUIRED)

# The header-only library. Ceres is used only by tricept/autodiff/ (ceres::Jet, header-only use).
add_library(tricept INTERFACE)
add_library(tricept::tricept ALIAS tricept)
target_compile_features(tricept INTERFACE cxx_std_20)
target_include_directories(tricept INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricept INTERFACE Eigen3::Eigen Ceres::ceres Threads::Threads)

install(TARGETS tricept EXPORT triceptTargets)
install(DIRECTORY include/tricept DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT triceptTargets NAMESPACE tricept:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tricept)
configure_package_config_file(cmake/triceptConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/triceptConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tricept)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/triceptConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/triceptConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/triceptConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tricept)

if(TRICEPT_BUILD_CLI OR TRICEPT_BUILD_TESTS OR TRICEPT_BUILD_FUZZERS)
  add_subdirectory(src/cli)
endif()

if(TRICEPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(TRICEPT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(TRICEPT_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built")
  endif()
endif()
