# Benchmarks (Google Benchmark) against the library in compiled mode.
foreach(bench tricept_bench:bench_kinematics tricept_bench_sweep:bench_sweep tricept_bench_mc:bench_monte_carlo tricept_bench_interval:bench_interval tricept_bench_calibration:bench_calibration tricept_bench_batch:bench_batch tricept_bench_design:bench_design tricept_bench_compensation:bench_compensation)
  string(REPLACE ":" ";" parts ${bench})
  list(GET parts 0 target)
  list(GET parts 1 source)
  add_executable(${target} ${source}.cpp)
  target_link_libraries(${target} PRIVATE tricept::compiled benchmark::benchmark Threads::Threads)
endforeach()
add_executable(tricept_certify_routes certify_routes.cpp)
target_link_libraries(tricept_certify_routes PRIVATE tricept::compiled Threads::Threads)
add_executable(tricept_brute_force_accuracy brute_force_accuracy.cpp)
target_link_libraries(tricept_brute_force_accuracy PRIVATE tricept::compiled Threads::Threads)
# The LinuxCNC module per call (loaded with dlopen, as rtapi_app loads it).
if(TARGET tricept_kins)
  add_executable(tricept_bench_linuxcnc bench_linuxcnc.cpp)
  target_include_directories(tricept_bench_linuxcnc PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_include_directories(tricept_bench_linuxcnc SYSTEM PRIVATE ${TRICEPT_LINUXCNC_INCLUDE_DIR})
  target_compile_definitions(tricept_bench_linuxcnc PRIVATE USPACE RTAPI _GNU_SOURCE realtime SIM
    TRICEPT_KINS_PATH="$<TARGET_FILE:tricept_kins>" TRICEPT_DEVIATED_CONFIG="${PROJECT_SOURCE_DIR}/data/tricept-full-deviated.yaml")
  target_link_libraries(tricept_bench_linuxcnc PRIVATE benchmark::benchmark ${CMAKE_DL_LIBS})
  set_target_properties(tricept_bench_linuxcnc PROPERTIES ENABLE_EXPORTS ON)
  add_dependencies(tricept_bench_linuxcnc tricept_kins)
endif()
# The stiffness: the library per point and the application's `stiffness --cube` (tricept_app).
add_executable(tricept_bench_stiffness bench_stiffness.cpp)
target_link_libraries(tricept_bench_stiffness PRIVATE tricept_app benchmark::benchmark Threads::Threads)
target_compile_definitions(tricept_bench_stiffness PRIVATE TRICEPT_STIFFNESS_CONFIG="${PROJECT_SOURCE_DIR}/data/tricept-stiffness.yaml")
# The acceptance tests' predictions (ISO 230-4's circular test) on the repeatability example.
add_executable(tricept_bench_acceptance bench_acceptance.cpp)
target_link_libraries(tricept_bench_acceptance PRIVATE tricept_app benchmark::benchmark Threads::Threads)
target_compile_definitions(tricept_bench_acceptance PRIVATE TRICEPT_REPEATABILITY_CONFIG="${PROJECT_SOURCE_DIR}/examples/iso9283/tricept-repeatability.yaml")
# The machine's history: a record added, the trend of 1,000 calibrations.
add_executable(tricept_bench_history bench_history.cpp)
target_link_libraries(tricept_bench_history PRIVATE tricept_app benchmark::benchmark Threads::Threads)
target_compile_definitions(tricept_bench_history PRIVATE TRICEPT_FULL_CONFIG="${PROJECT_SOURCE_DIR}/data/tricept-full.yaml"
                           TRICEPT_DEVIATED_CONFIG="${PROJECT_SOURCE_DIR}/data/tricept-full-deviated.yaml")
