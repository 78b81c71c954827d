# libFuzzer targets; configure with clang and the sanitizers for the whole build (.ci/run builds
# them with the sanitizer suite), e.g.
#   CXX=clang++ cmake -S . -B build-fuzz -DTRICEPT_BUILD_FUZZERS=ON -DTRICEPT_BUILD_TESTS=OFF \
#     -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all -g -O1"
foreach(target fuzz_config fuzz_cli fuzz_path fuzz_measurements fuzz_design_spec fuzz_acceptance fuzz_history)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE tricept_cli)
  target_compile_options(${target} PRIVATE ${TRICEPT_COVERAGE_FLAGS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
