# Build-tuning knobs: how tricept's own build compiles (flags per group of files, unity builds),
# measured on the 2-core machine it is developed on (docs/benchmarks.md, "Build times") and set
# by .ci/run's sanitizer stage. Not what a user chooses; the options a user sets are in the top
# CMakeLists.txt, documented in docs/library.md ("Build options"). ctest architecture_cmake_options
# keeps every TRICEPT_* cache variable in one of the two places.

# tricept::compiled (src/lib):
# Extra flags for the files where the sweep's, the certification's and the calibration's Jet,
# interval and Ceres code runs (the sanitizer stage lightens the instrumentation there only:
# docs/reliability.md, "Sanitizers").
set(TRICEPT_HOT_FLAGS "" CACHE STRING "Extra compile flags for the sweep's, the certification's and the calibration's files of src/lib")
# Extra flags for every file of the library (the sanitizer stage keeps it at -O2 while the CLI,
# the tests and the fuzzers build at -O1).
set(TRICEPT_COMPILED_FLAGS "" CACHE STRING "Extra compile flags for tricept::compiled's files")
# Coverage instrumentation for the fuzzers (e.g. -fsanitize=fuzzer-no-link): only the code the
# fuzz targets run (the library, the CLI core, fuzz/).
set(TRICEPT_COVERAGE_FLAGS "" CACHE STRING "Compile flags for the code the fuzz targets exercise")
# Three unity groups of the files that instantiate the same Eigen, Jet and Ceres code; OFF: a
# change to one .txx recompiles its file only.
option(TRICEPT_LIBRARY_UNITY_BUILD "Compile tricept::compiled's files in three unity groups" ON)

# The CLI core (src/io, src/app, src/cli):
# -O2 where a Release build is at -O3 (documents, text, tables: -O3 costs compile time for no run
# time); "" leaves the release flags alone.
set(TRICEPT_APP_OPTIMIZATION "-O2" CACHE STRING "Optimization flag for io/, app/ and cli/ in a Release build (\"\": the release flags)")
# One translation unit for every 8 files; OFF recompiles only the file changed.
option(TRICEPT_CLI_UNITY_BUILD "Compile the CLI core as a unity build" ON)

# The test suite (tests/):
# Catch2's main at -O1: the runner, whose speed does not matter, and the largest file to compile.
set(TRICEPT_TEST_MAIN_FLAGS "-O1" CACHE STRING "Compile flags of the Catch2 main (tests/main.cpp)")
# The suite's own files at -O1: they hold assertions and drive the library's compiled code.
set(TRICEPT_TESTS_FLAGS "-O1" CACHE STRING "Compile flags of the suite's own files (tests/*.cpp)")
# The suite's objects of another build folder of this source, linked instead of compiled
# (.ci/run's sanitizer build links the first stage's: tests/CMakeLists.txt says why that is sound).
set(TRICEPT_TESTS_OBJECTS_FROM "" CACHE PATH "Another build folder of this source whose suite objects tricept_tests links instead of compiling its own (.ci/run's sanitizer build)")
# Five units of about equal compile time; OFF: one file changed recompiles that file alone.
option(TRICEPT_TESTS_UNITY_BUILD "Compile the suite as a unity build" ON)
