add_executable(tricept_bench bench_kinematics.cpp)
target_link_libraries(tricept_bench PRIVATE tricept::tricept benchmark::benchmark)
