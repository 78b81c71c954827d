add_executable(tricept_bench bench_kinematics.cpp)
target_link_libraries(tricept_bench PRIVATE tricept::tricept benchmark::benchmark)
add_executable(tricept_bench_sweep bench_sweep.cpp)
target_link_libraries(tricept_bench_sweep PRIVATE tricept::tricept benchmark::benchmark Threads::Threads)
