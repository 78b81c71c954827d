cmake_minimum_required(VERSION 3.20)
project(tricept VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Kinematics and positioning uncertainty of Tricept-type parallel kinematic machines")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# A static library's objects do not wait for the libraries it links (only its users' links do):
# both cores busy from the start of a fresh build.
set(CMAKE_OPTIMIZE_DEPENDENCIES ON)
option(TRICEPT_BUILD_CLI "Build the tricept-unc command-line tool" ON)
option(TRICEPT_BUILD_TESTS "Build the tests" ON)
option(TRICEPT_BUILD_BENCH "Build the benchmarks (Google Benchmark)" ON)
option(TRICEPT_BUILD_FUZZERS "Build the libFuzzer targets (clang)" OFF)
option(TRICEPT_BUILD_COMPILED "Build tricept::compiled, the heavy analyses compiled once (docs/library.md)" ON)
option(TRICEPT_USE_CCACHE "Use ccache as the compiler launcher when it is installed" ON)
# The build-tuning knobs (flags per group of files, unity builds), apart from the options above.
include(cmake/TriceptBuildTuning.cmake)

# ccache when it is there (never required); an explicit launcher wins.
if(TRICEPT_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(TRICEPT_CCACHE ccache)
  if(TRICEPT_CCACHE)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${TRICEPT_CCACHE})
    message(STATUS "ccache: ${TRICEPT_CCACHE}")
  endif()
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
# Eigen's heap ABI under GCC's AddressSanitizer. GCC defines __SANITIZE_ADDRESS__, and Eigen then
# takes malloc as unaligned: it allocates with its own offset scheme (malloc + 16, the original
# pointer stored in front) and frees accordingly. Debian's Ceres (a static libceres.a, built
# without ASan) frees with plain free(). An Eigen matrix allocated by our code's copy of an
# inline Eigen function and freed inside Ceres is then a bad free (found by the pytest suite under
# ASan: Covariance::GetCovarianceBlock from tricept::calibrate). glibc's and ASan's malloc both
# return 16-byte-aligned blocks on LP64, and EIGEN_DEFAULT_ALIGN_BYTES is 16 without AVX, so
# telling Eigen so restores the one ABI Ceres was built with. Clang 14 does not define the macro
# (no mismatch). A project of your own built with GCC's ASan against Debian's Ceres needs the
# same definition (docs/reliability.md, "Sanitizers").
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  message(STATUS "GCC AddressSanitizer: EIGEN_MALLOC_ALREADY_ALIGNED=1 (Ceres' heap ABI)")
endif()
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only: Boost.Math's TOMS 748 root finder (the sweep)
# Header-only: the SIMD batches of tricept/batch.hpp. Only its headers are used (Debian's CMake
# target names an xtl library that is neither needed nor installed).
find_path(TRICEPT_XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)

# tricept::kinematics: layers 0-2 (tricept/kinematics.hpp), Eigen only, for controllers.
add_library(tricept_kinematics INTERFACE)
add_library(tricept::kinematics ALIAS tricept_kinematics)
set_target_properties(tricept_kinematics PROPERTIES EXPORT_NAME kinematics)
target_compile_features(tricept_kinematics INTERFACE cxx_std_20)
target_include_directories(tricept_kinematics INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tricept_kinematics INTERFACE Eigen3::Eigen)

# tricept::tricept: the whole library, header-only. Ceres is used only by tricept/autodiff/ and
# the analyses (ceres::Jet, header-only use).
add_library(tricept INTERFACE)
add_library(tricept::tricept ALIAS tricept)
target_link_libraries(tricept INTERFACE tricept_kinematics Ceres::ceres Boost::headers Threads::Threads)
target_include_directories(tricept SYSTEM INTERFACE $<BUILD_INTERFACE:${TRICEPT_XSIMD_INCLUDE_DIR}>)

# tricept::compiled: the same headers in compiled mode (TRICEPT_COMPILED): the analyses and the
# autodiff sensitivities are compiled once here, and a file that includes their headers parses
# declarations only. Used by the CLI, the tests, the benchmarks and the fuzzers.
set(TRICEPT_TARGETS tricept_kinematics tricept)
if(TRICEPT_BUILD_COMPILED OR TRICEPT_BUILD_CLI OR TRICEPT_BUILD_TESTS OR TRICEPT_BUILD_FUZZERS OR TRICEPT_BUILD_BENCH)
  add_library(tricept_compiled STATIC
    src/lib/sensitivity.cpp src/lib/sweep.cpp src/lib/certify.cpp src/lib/monte_carlo.cpp src/lib/coverage.cpp src/lib/workspace.cpp
    src/lib/calibration.cpp src/lib/calibration_plan.cpp src/lib/batch.cpp src/lib/design.cpp src/lib/compensation.cpp src/lib/acceptance.cpp
    src/lib/kinematics.cpp)
  add_library(tricept::compiled ALIAS tricept_compiled)
  set_target_properties(tricept_compiled PROPERTIES EXPORT_NAME compiled POSITION_INDEPENDENT_CODE ON
                                                    OUTPUT_NAME tricept)
  target_compile_definitions(tricept_compiled PUBLIC TRICEPT_COMPILED)
  target_link_libraries(tricept_compiled PUBLIC tricept)
  target_compile_options(tricept_compiled PRIVATE -Wall -Wextra)
  # TRICEPT_HOT_FLAGS, TRICEPT_COMPILED_FLAGS, TRICEPT_COVERAGE_FLAGS: cmake/TriceptBuildTuning.cmake.
  target_compile_options(tricept_compiled PRIVATE ${TRICEPT_COMPILED_FLAGS})
  target_compile_options(tricept_compiled PRIVATE ${TRICEPT_COVERAGE_FLAGS})
  if(TRICEPT_HOT_FLAGS)
    set_source_files_properties(src/lib/sweep.cpp src/lib/certify.cpp src/lib/calibration.cpp src/lib/calibration_plan.cpp
                                src/lib/compensation.cpp src/lib/acceptance.cpp src/lib/kinematics.cpp
                                PROPERTIES COMPILE_OPTIONS "${TRICEPT_HOT_FLAGS}")
  endif()
  # Three unity groups of the files that instantiate the same Eigen, Jet and Ceres code (each group
  # compiles it once): the calibration's (calibration, planning, acceptance tests), the
  # certification's (intervals: certify, the inscribed cube, the design metrics) and the
  # propagation's (sweep, sensitivities, compensation, Monte Carlo, coverage). Their compiler time
  # in a fresh build 172 s one by one -> 138 s in the three units (docs/benchmarks.md, "Build
  # times"). The batch kernels stay
  # files of their own (their definitions' switch, their AVX2 flags). Off where TRICEPT_HOT_FLAGS
  # lightens the sanitizers file by file, and with -DTRICEPT_LIBRARY_UNITY_BUILD=OFF (a change to one
  # .txx then recompiles its file only).
  if(TRICEPT_LIBRARY_UNITY_BUILD AND NOT TRICEPT_HOT_FLAGS)
    set_target_properties(tricept_compiled PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
    set_source_files_properties(src/lib/calibration.cpp src/lib/calibration_plan.cpp src/lib/acceptance.cpp
                                PROPERTIES UNITY_GROUP calibration)
    set_source_files_properties(src/lib/certify.cpp src/lib/workspace.cpp src/lib/design.cpp
                                PROPERTIES UNITY_GROUP certification)
    set_source_files_properties(src/lib/sweep.cpp src/lib/sensitivity.cpp src/lib/compensation.cpp src/lib/monte_carlo.cpp
                                src/lib/coverage.cpp src/lib/kinematics.cpp PROPERTIES UNITY_GROUP propagation)
  endif()
  # The batch kernels for AVX2 + FMA and for AVX-512F, each in its own file, chosen at run time:
  # the widest the CPU has (tricept/batch_entry_points.txx, `detail::batch_isa`).
  include(CheckCXXCompilerFlag)
  include(CMakeDependentOption)
  check_cxx_compiler_flag("-mavx2 -mfma" TRICEPT_COMPILER_HAS_AVX2)
  check_cxx_compiler_flag("-mavx512f -mavx2 -mfma" TRICEPT_COMPILER_HAS_AVX512)
  option(TRICEPT_SIMD_DISPATCH "Batch kernels for AVX2 + FMA, chosen at run time (x86-64)" ${TRICEPT_COMPILER_HAS_AVX2})
  cmake_dependent_option(TRICEPT_SIMD_AVX512 "Batch kernels for AVX-512F too, chosen at run time" ON
                         "TRICEPT_SIMD_DISPATCH;TRICEPT_COMPILER_HAS_AVX512" OFF)
  set(TRICEPT_BATCH_SOURCES src/lib/batch.cpp)
  if(TRICEPT_SIMD_DISPATCH)
    target_sources(tricept_compiled PRIVATE src/lib/batch_avx2.cpp)
    list(APPEND TRICEPT_BATCH_SOURCES src/lib/batch_avx2.cpp)
    set_source_files_properties(src/lib/batch_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
    if(TRICEPT_SIMD_AVX512)
      target_sources(tricept_compiled PRIVATE src/lib/batch_avx512.cpp)
      list(APPEND TRICEPT_BATCH_SOURCES src/lib/batch_avx512.cpp)
      set_source_files_properties(src/lib/batch_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma")
      set_property(SOURCE ${TRICEPT_BATCH_SOURCES} APPEND PROPERTY COMPILE_DEFINITIONS TRICEPT_SIMD_AVX512)
    endif()
    set_property(SOURCE ${TRICEPT_BATCH_SOURCES} APPEND PROPERTY COMPILE_DEFINITIONS TRICEPT_SIMD_DISPATCH)
  endif()
  # Clang's inliner leaves Eigen's assignment loops over xsimd batches out of line at its default
  # threshold (225): the batch kernels then ran 8 % slower than GCC's (the paper's U_y). At 1000
  # they run 7-14 % faster than GCC's, for 0.9 s more compile time (docs/benchmarks.md,
  # "Compilers"). The same threshold for the whole library made the sweeps 8-30 % faster too, but
  # the first quick-start command 5 s longer: not taken.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set_property(SOURCE ${TRICEPT_BATCH_SOURCES} APPEND PROPERTY COMPILE_OPTIONS -mllvm -inline-threshold=1000)
  endif()
  list(APPEND TRICEPT_TARGETS tricept_compiled)
endif()

install(TARGETS ${TRICEPT_TARGETS} EXPORT triceptTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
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

# The Python module (src/python, docs/python.md): built when pybind11 and Python's headers are
# found. Debian's own interpreter by default (numpy and pytest are its packages; another python3
# earlier on PATH may lack them): -DPython_EXECUTABLE=... picks another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
set(TRICEPT_PYTHON_DEFAULT OFF)
if(pybind11_FOUND AND Python_Development.Module_FOUND)
  set(TRICEPT_PYTHON_DEFAULT ON)
endif()
option(TRICEPT_BUILD_PYTHON "Build the Python module tricept (pybind11)" ${TRICEPT_PYTHON_DEFAULT})
# The tool's code above the library (src/: io, design, report, app, cli): for the command line,
# the tests, the fuzzers and the Python module.
if(TRICEPT_BUILD_CLI OR TRICEPT_BUILD_TESTS OR TRICEPT_BUILD_FUZZERS OR TRICEPT_BUILD_PYTHON)
  add_subdirectory(src)
endif()

if(TRICEPT_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "TRICEPT_BUILD_PYTHON: pybind11 not found (Debian: apt-get install pybind11-dev python3-dev)")
  endif()
  set_target_properties(tricept_app tricept_cli PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_subdirectory(src/python)
  message(STATUS "Python module: ${Python_EXECUTABLE} (${Python_VERSION})")
else()
  message(STATUS "Python module: not built (pybind11 or Python's headers not found)")
endif()

if(TRICEPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(TRICEPT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# The API reference (Doxygen), when doxygen is installed: cmake --build build --target docs
find_program(TRICEPT_DOXYGEN doxygen)
if(TRICEPT_DOXYGEN)
  configure_file(docs/Doxyfile.in ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile @ONLY)
  add_custom_target(docs COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/docs
                    COMMAND ${TRICEPT_DOXYGEN} ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile
                    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                    COMMENT "API reference (Doxygen) into ${CMAKE_CURRENT_BINARY_DIR}/docs/html" VERBATIM)
endif()

if(TRICEPT_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    # Built on demand (`cmake --build build --target tricept_bench_sweep`, docs/benchmarks.md), not by
    # `cmake --build build`: their compile time was a tenth of a fresh build's, for programs run by hand.
    add_subdirectory(bench EXCLUDE_FROM_ALL)
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built")
  endif()
endif()
