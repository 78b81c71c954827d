find_package(Catch2 2.13 REQUIRED)
include(Catch)

# One test binary (the build stays lean); the Catch2 main in its own translation unit.
add_executable(tricept_tests
  main.cpp test_kinematics.cpp test_uncertainty.cpp test_no_malloc.cpp test_config.cpp test_cli.cpp test_sweep.cpp test_monte_carlo.cpp test_edge_cases.cpp test_full_model.cpp test_certify.cpp)
target_include_directories(tricept_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tricept_tests PRIVATE tricept::tricept tricept_cli_core Catch2::Catch2)
# Every Eigen allocation asserts while forbidden (test_no_malloc.cpp); asserts stay on.
target_compile_definitions(tricept_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC
  TRICEPT_DATA_DIR="${PROJECT_SOURCE_DIR}/data" TRICEPT_CLI="$<TARGET_FILE:tricept-unc>")
target_compile_options(tricept_tests PRIVATE -Wall -Wextra -UNDEBUG)
add_dependencies(tricept_tests tricept-unc)
catch_discover_tests(tricept_tests)

# An outside project that finds the installed package: install into a scratch prefix, then
# configure, build and run tests/consumer against it.
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
