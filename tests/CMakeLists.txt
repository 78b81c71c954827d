find_package(Catch2 2.13 REQUIRED)
include(Catch)

# The Catch2 main, compiled once for both test binaries. It is the runner (the registry, the
# reporters), whose speed does not matter, and the largest file to compile (Catch2's single
# header): at -O1 (24 s -> under 10 s with g++); the sanitizer stage compiles it without the
# sanitizers too (46 s under them with clang).
# TRICEPT_TEST_MAIN_FLAGS: cmake/TriceptBuildTuning.cmake.
add_library(tricept_catch_main OBJECT main.cpp)
target_link_libraries(tricept_catch_main PUBLIC Catch2::Catch2)
target_compile_options(tricept_catch_main PRIVATE ${TRICEPT_TEST_MAIN_FLAGS})

# The suite: the library in compiled mode (through the command line and the application layer),
# Release and NDEBUG as the library, so every inline function has one definition. Its own files
# at -O1 (TRICEPT_TESTS_FLAGS): they hold assertions and drive the computing that the library
# compiled with its own flags, and -O1 compiles them in about two thirds of -O3's time
# (docs/benchmarks.md, "Build times").
# The suite's files in an object library that waits for nothing (CMAKE_OPTIMIZE_DEPENDENCIES: not
# for the libraries it links, nor for tricept-unc, which only the tests' run needs), so that it
# compiles beside the library; the executable links it once all are built.
# TRICEPT_CLI: tricept-unc's path from the test binary's folder, resolved at run time
# (tests/support/cli_runner.hpp: cli_path), so that no object names one build's folder.
file(RELATIVE_PATH tricept_cli_from_tests "${CMAKE_CURRENT_BINARY_DIR}" "${PROJECT_BINARY_DIR}/tricept-unc")
add_library(tricept_tests_objects OBJECT
  test_kinematics.cpp test_uncertainty.cpp test_config.cpp test_cli.cpp test_sweep.cpp test_monte_carlo.cpp
  test_edge_cases.cpp test_full_model.cpp test_certify.cpp test_calibration.cpp test_calibration_cli.cpp test_batch.cpp test_path.cpp test_design.cpp
  test_compensation.cpp test_acceptance.cpp test_joint_limits.cpp test_stiffness.cpp test_temperature.cpp test_iso230_4.cpp
  test_tool_length.cpp test_history.cpp)
target_include_directories(tricept_tests_objects PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tricept_tests_objects PRIVATE tricept_cli Catch2::Catch2)
target_compile_definitions(tricept_tests_objects PRIVATE
  TRICEPT_DATA_DIR="${PROJECT_SOURCE_DIR}/data" TRICEPT_CLI="${tricept_cli_from_tests}"
  # Which wide batch kernels the library was built with (the ISA test compares them with the CPU's).
  TRICEPT_TEST_AVX2=$<BOOL:${TRICEPT_SIMD_DISPATCH}> TRICEPT_TEST_AVX512=$<BOOL:${TRICEPT_SIMD_AVX512}>)
# TRICEPT_TESTS_FLAGS: cmake/TriceptBuildTuning.cmake.
target_compile_options(tricept_tests_objects PRIVATE -Wall -Wextra ${TRICEPT_TESTS_FLAGS})
# TRICEPT_TESTS_OBJECTS_FROM (cmake/TriceptBuildTuning.cmake): the suite's objects of another
# build of this source tree, linked here instead of compiled again: .ci/run's sanitizer build
# links the first stage's (the same sources, definitions and -O1, and no sanitizer in either:
# the instrumented code is the library's, the command line's and the application layer's, which
# this build compiles; the first stage's have NDEBUG, which changes no layout here). It saves
# the suite's compile, a third of that build's CPU time (docs/benchmarks.md, "Build times").
if(TRICEPT_TESTS_OBJECTS_FROM)
  if(NOT TRICEPT_TESTS_UNITY_BUILD)
    message(FATAL_ERROR "TRICEPT_TESTS_OBJECTS_FROM needs TRICEPT_TESTS_UNITY_BUILD (the objects' names are the unity groups')")
  endif()
  set(tricept_tests_prebuilt "")
  foreach(group a b c d e)
    list(APPEND tricept_tests_prebuilt
         "${TRICEPT_TESTS_OBJECTS_FROM}/tests/CMakeFiles/tricept_tests_objects.dir/Unity/unity_${group}_cxx.cxx.o")
  endforeach()
  set_source_files_properties(${tricept_tests_prebuilt} PROPERTIES EXTERNAL_OBJECT TRUE GENERATED TRUE)
  set(tricept_tests_object_files ${tricept_tests_prebuilt})
  set_target_properties(tricept_tests_objects PROPERTIES EXCLUDE_FROM_ALL TRUE)
else()
  set(tricept_tests_object_files $<TARGET_OBJECTS:tricept_tests_objects>)
endif()
add_executable(tricept_tests ${tricept_tests_object_files})
target_link_libraries(tricept_tests PRIVATE tricept_cli tricept_catch_main Catch2::Catch2)
add_dependencies(tricept_tests tricept-unc)
# -w NoTests: a ctest name that matches no test case fails (a ';' in a name once split it in two,
# and both halves ran nothing and passed).
catch_discover_tests(tricept_tests EXTRA_ARGS -w NoTests)
# Test files to one translation unit: Catch2's, Eigen's and the JSON's headers parsed and
# their templates instantiated (in the sanitizer stage of .ci/run: instrumented) once a batch
# instead of once a file (docs/benchmarks.md, "Build times"); a precompiled header of Catch2,
# Eigen and the JSON made it slower. OFF: one file changed recompiles that file alone.
# Five units of about equal compile time (measured per unit with g++ -O1 and clang under the
# sanitizers: certify, calibration, cli and uncertainty are the heaviest files), so that no unit
# ends the build alone.
# TRICEPT_TESTS_UNITY_BUILD: cmake/TriceptBuildTuning.cmake.
if(TRICEPT_TESTS_UNITY_BUILD)
  set_target_properties(tricept_tests_objects PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set_source_files_properties(test_certify.cpp test_config.cpp test_stiffness.cpp test_history.cpp PROPERTIES UNITY_GROUP a)
  set_source_files_properties(test_uncertainty.cpp test_full_model.cpp test_edge_cases.cpp test_batch.cpp PROPERTIES UNITY_GROUP b)
  set_source_files_properties(test_calibration.cpp test_compensation.cpp PROPERTIES UNITY_GROUP c)
  set_source_files_properties(test_sweep.cpp test_kinematics.cpp test_calibration_cli.cpp test_path.cpp test_joint_limits.cpp PROPERTIES UNITY_GROUP d)
  set_source_files_properties(test_cli.cpp test_monte_carlo.cpp test_design.cpp test_acceptance.cpp PROPERTIES UNITY_GROUP e)
endif()

# The controller paths in header-only mode, on their own (TRICEPT_BUILD_HEADER_ONLY_TESTS: the
# sanitizer stage of .ci/run leaves them out, as their code paths run in the suite too): every Eigen allocation asserts while
# forbidden (EIGEN_RUNTIME_NO_MALLOC, asserts on). Nothing else is linked into this binary, so
# its Eigen settings meet no other definition.
option(TRICEPT_BUILD_HEADER_ONLY_TESTS "Build the header-only no-allocation tests" ON)
if(TRICEPT_BUILD_HEADER_ONLY_TESTS)
add_executable(tricept_header_only_tests test_no_malloc.cpp)
target_include_directories(tricept_header_only_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tricept_header_only_tests PRIVATE tricept::tricept tricept_catch_main Catch2::Catch2)
target_compile_definitions(tricept_header_only_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(tricept_header_only_tests PRIVATE -Wall -Wextra -UNDEBUG)
catch_discover_tests(tricept_header_only_tests EXTRA_ARGS -w NoTests)
endif()

# An outside project that finds the installed package: install into a scratch prefix, then
# configure, build and run tests/consumer against it with the compiler CXX (WORK: its folder).
function(tricept_consumer_test name cxx work)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR} ${ARGN}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${work} -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${cxx}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
endfunction()
set(TRICEPT_CONSUMER_PYTHON "")
if(TRICEPT_BUILD_PYTHON)
  set(TRICEPT_CONSUMER_PYTHON -DPYTHON=${Python_EXECUTABLE} -DPYTHON_DIR=${TRICEPT_PYTHON_INSTALL_DIR})
endif()
tricept_consumer_test(consumer_find_package ${CMAKE_CXX_COMPILER} consumer-work ${TRICEPT_CONSUMER_PYTHON}
                      "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}")
# The longest test (it configures and builds a project): started first, so that it overlaps the
# others instead of ending the run alone.
set_tests_properties(consumer_find_package PROPERTIES COST 10000)
# The same package from a project built with the other compiler (GCC for a Clang build, the
# README's, and Clang for a GCC one): a controller or an analysis tool is compiled with whatever
# its own project uses, and the package's headers and its static library must serve both.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  find_program(TRICEPT_OTHER_CXX NAMES g++ DOC "The other compiler of the consumer test")
elseif(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  find_program(TRICEPT_OTHER_CXX NAMES clang++ DOC "The other compiler of the consumer test")
endif()
if(TRICEPT_OTHER_CXX)
  tricept_consumer_test(consumer_other_compiler ${TRICEPT_OTHER_CXX} consumer-other-work)
  set_tests_properties(consumer_other_compiler PROPERTIES COST 9000)
endif()

# The Python module's tests (pytest, tests/python), one ctest entry per file so that they run
# beside the others, and the example script; registered when the interpreter has numpy and
# pytest (Debian: python3-numpy python3-pytest; the example also needs python3-matplotlib).
if(TRICEPT_BUILD_PYTHON)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy, pytest" RESULT_VARIABLE TRICEPT_PYTEST_MISSING
                  OUTPUT_QUIET ERROR_QUIET)
  if(TRICEPT_PYTEST_MISSING)
    message(STATUS "Python tests: not registered (${Python_EXECUTABLE} lacks numpy or pytest)")
  else()
    set(TRICEPT_PYTHON_ENV PYTHONPATH=${PROJECT_BINARY_DIR}/python TRICEPT_CLI=$<TARGET_FILE:tricept-unc>
                           TRICEPT_DATA=${PROJECT_SOURCE_DIR}/data MPLBACKEND=Agg PYTHONDONTWRITEBYTECODE=1)
    foreach(file test_arrays test_documents test_example test_iso9283 test_iso230_2 test_iso230_4 test_stiffness test_history)
      add_test(NAME python_${file}
               COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/${file}.py)
      set_tests_properties(python_${file} PROPERTIES ENVIRONMENT "${TRICEPT_PYTHON_ENV}" COST 500)
    endforeach()
    # pip install . into a fresh venv (Debian's setuptools, offline), then import from elsewhere.
    execute_process(COMMAND ${Python_EXECUTABLE} -c "import venv, ensurepip, setuptools, wheel" RESULT_VARIABLE TRICEPT_VENV_MISSING
                    OUTPUT_QUIET ERROR_QUIET)
    if(NOT TRICEPT_VENV_MISSING)
      add_test(NAME python_pip_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/pip_install.sh ${PROJECT_SOURCE_DIR}
                                               ${PROJECT_BINARY_DIR} ${Python_EXECUTABLE})
      set_tests_properties(python_pip_install PROPERTIES COST 400)
    else()
      message(STATUS "Python packaging test: not registered (${Python_EXECUTABLE} lacks venv, ensurepip, setuptools or wheel)")
    endif()
  endif()
endif()

# The architecture's rules (docs/architecture.md): includes run one way between the folders of
# src/, the command-line parser only in src/cli, no redirection of the config or the output.
# Any python3 runs these scripts: the interpreter of the module (Python_EXECUTABLE), or python3
# on PATH (FindPython3 took 1.7 s of the configure step to find an interpreter again).
if(Python_EXECUTABLE)
  set(TRICEPT_SCRIPT_PYTHON ${Python_EXECUTABLE})
else()
  find_program(TRICEPT_SCRIPT_PYTHON python3)
endif()
if(TRICEPT_SCRIPT_PYTHON)
  add_test(NAME architecture_layers COMMAND ${TRICEPT_SCRIPT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_layers.py
           ${PROJECT_SOURCE_DIR})
  # No function over 120 lines but those still listed to split, none of which may grow (issue 52).
  add_test(NAME architecture_function_length COMMAND ${TRICEPT_SCRIPT_PYTHON}
           ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_function_length.py ${PROJECT_SOURCE_DIR})
  # A user's build options documented, the tuning knobs in one file (issue 52).
  add_test(NAME architecture_cmake_options COMMAND ${TRICEPT_SCRIPT_PYTHON}
           ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_cmake_options.py ${PROJECT_SOURCE_DIR})
  # Typed options, no scratch folders in the analyses and the report (issue 52).
  add_test(NAME architecture_app_rules COMMAND ${TRICEPT_SCRIPT_PYTHON}
           ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_app_rules.py ${PROJECT_SOURCE_DIR})
  # The double IK and FK compiled once (extern template in compiled mode): one object of the
  # library defines each, none above it.
  if(TARGET tricept_app AND TARGET tricept_cli)
    add_test(NAME single_kinematics_instantiation COMMAND ${TRICEPT_SCRIPT_PYTHON}
             ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_instantiations.py ${CMAKE_NM}
             "$<TARGET_OBJECTS:tricept_compiled>"
             "$<TARGET_OBJECTS:tricept_app>;$<TARGET_OBJECTS:tricept_io>;$<TARGET_OBJECTS:tricept_cli>;${tricept_tests_object_files}")
  endif()
  # Durable output: each file synced before its rename, its folder after (needs strace).
  find_program(TRICEPT_STRACE strace)
  if(TRICEPT_STRACE AND TARGET tricept-unc)
    add_test(NAME durable_output COMMAND ${TRICEPT_SCRIPT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/durability/check_fsync.py
             $<TARGET_FILE:tricept-unc> ${CMAKE_CURRENT_BINARY_DIR}/durability)
    set_tests_properties(durable_output PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  # Every command example of README.md against the tool's output, to the printed digits.
  if(TARGET tricept-unc)
    add_test(NAME readme_examples COMMAND ${TRICEPT_SCRIPT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/readme/check_readme.py
             ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:tricept-unc> ${CMAKE_CURRENT_BINARY_DIR}/readme)
  endif()
  # The history database under concurrency and faults, SQLite and a PostgreSQL server of its
  # own (skipped, exit 77, where the server is not installed).
  if(TARGET tricept-unc)
    foreach(backend sqlite postgresql)
      add_test(NAME history_database_${backend} COMMAND ${TRICEPT_SCRIPT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/history/check_database.py
               $<TARGET_FILE:tricept-unc> ${CMAKE_CURRENT_BINARY_DIR}/history-${backend} ${backend} ${PROJECT_SOURCE_DIR}/data)
      set_tests_properties(history_database_${backend} PROPERTIES SKIP_RETURN_CODE 77)
    endforeach()
  endif()
  # The documentation's links stay inside the repository.
  add_test(NAME doc_links COMMAND ${TRICEPT_SCRIPT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_doc_links.py
           ${PROJECT_SOURCE_DIR})
endif()

# tricept-unc report (tests/report): the page against the commands' JSON, with pytest; and the
# page rendered in headless Chromium (DOM, screenshot, PDF page count with pdfinfo) when Chromium
# is installed (.ci/run installs Debian's chromium and poppler-utils).
if(Python_EXECUTABLE OR EXISTS /usr/bin/python3)
  set(TRICEPT_TEST_PYTHON ${Python_EXECUTABLE})
  if(NOT TRICEPT_TEST_PYTHON)
    set(TRICEPT_TEST_PYTHON /usr/bin/python3)
  endif()
  execute_process(COMMAND ${TRICEPT_TEST_PYTHON} -c "import pytest, matplotlib" RESULT_VARIABLE TRICEPT_REPORT_PYTEST_MISSING
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT TRICEPT_REPORT_PYTEST_MISSING)
    set(TRICEPT_REPORT_ENV TRICEPT_CLI=$<TARGET_FILE:tricept-unc> TRICEPT_DATA=${PROJECT_SOURCE_DIR}/data MPLBACKEND=Agg
                           PYTHONDONTWRITEBYTECODE=1)
    # report_smoke: one light report (the sanitizer stage runs it; report_page's full reports
    # under the sanitizers took 100 s).
    add_test(NAME report_smoke COMMAND ${TRICEPT_TEST_PYTHON} -m pytest -q -p no:cacheprovider -k "smoke"
             ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.py)
    add_test(NAME report_page COMMAND ${TRICEPT_TEST_PYTHON} -m pytest -q -p no:cacheprovider -k "not chromium and not smoke"
             ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.py)
    set_tests_properties(report_smoke report_page PROPERTIES ENVIRONMENT "${TRICEPT_REPORT_ENV}")
    # Started early, so that they overlap the others instead of ending the run alone.
    set_tests_properties(report_page report_smoke PROPERTIES COST 1000)
    # tricept-unc design (tests/design): threads, MPI ranks (mpirun -np 3 when built with MPI),
    # SIGINT, kill -9 and a killed rank with --resume, checkpoints, the front's configs.
    set(TRICEPT_DESIGN_ENV ${TRICEPT_REPORT_ENV})
    if(TRICEPT_WITH_MPI)
      list(APPEND TRICEPT_DESIGN_ENV TRICEPT_MPIEXEC=${MPIEXEC_EXECUTABLE})
    endif()
    # design_smoke: the light part (the sanitizer stage runs it; Open MPI is not run there).
    add_test(NAME design_cli COMMAND ${TRICEPT_TEST_PYTHON} -m pytest -q -p no:cacheprovider
             ${CMAKE_CURRENT_SOURCE_DIR}/design/test_design.py)
    add_test(NAME design_smoke COMMAND ${TRICEPT_TEST_PYTHON} -m pytest -q -p no:cacheprovider
             -k "thread_count or bad_specs or no_feasible or outputs" ${CMAKE_CURRENT_SOURCE_DIR}/design/test_design.py)
    set_tests_properties(design_cli design_smoke PROPERTIES ENVIRONMENT "${TRICEPT_DESIGN_ENV}" COST 1000)
    find_program(TRICEPT_CHROMIUM NAMES chromium chromium-browser)
    find_program(TRICEPT_PDFINFO pdfinfo)
    if(TRICEPT_CHROMIUM AND TRICEPT_PDFINFO)
      add_test(NAME report_in_chromium COMMAND ${TRICEPT_TEST_PYTHON} -m pytest -q -p no:cacheprovider -k "chromium"
               ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.py)
      set_tests_properties(report_in_chromium PROPERTIES ENVIRONMENT "${TRICEPT_REPORT_ENV}" COST 1000)
    else()
      message(STATUS "report_in_chromium: not registered (chromium or pdfinfo not found; Debian: chromium poppler-utils)")
    endif()
  else()
    message(STATUS "report tests: not registered (${TRICEPT_TEST_PYTHON} lacks pytest or matplotlib)")
  endif()
endif()

# The LinuxCNC kinematics module outside LinuxCNC (its parameters, its kinematics against the
# library's, no allocation): a harness that loads the built module in place of rtapi_app, on the
# deviated machine, whose rod offsets and scales make commanded and joint-to-joint lengths differ.
if(TARGET tricept_kins)
  add_executable(tricept_kins_harness linuxcnc/kins_harness.cpp)
  target_include_directories(tricept_kins_harness SYSTEM PRIVATE ${TRICEPT_LINUXCNC_INCLUDE_DIR})
  target_include_directories(tricept_kins_harness PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(tricept_kins_harness PRIVATE USPACE RTAPI _GNU_SOURCE realtime SIM)
  target_link_libraries(tricept_kins_harness PRIVATE tricept_io tricept_kinematics ${CMAKE_DL_LIBS})
  target_compile_options(tricept_kins_harness PRIVATE -Wall -Wextra)
  set_target_properties(tricept_kins_harness PROPERTIES ENABLE_EXPORTS ON)  # its HAL stubs, for the module
  add_dependencies(tricept_kins_harness tricept_kins)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/kins-work)
  add_test(NAME linuxcnc_module
           COMMAND tricept_kins_harness $<TARGET_FILE:tricept_kins> ${PROJECT_SOURCE_DIR}/data/tricept-full-deviated.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/kins-work)
endif()
# examples/linuxcnc is the generator's output for the paper's machine (no LinuxCNC needed).
if(TRICEPT_BUILD_CLI AND Python_EXECUTABLE)
  add_test(NAME linuxcnc_example COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/linuxcnc/check_example.py
           ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tricept-unc> ${CMAKE_CURRENT_BINARY_DIR}/kins-work)
endif()
# LinuxCNC itself, headless, running programs on the module (tools/linuxcnc-run.sh): when the
# module, the Python module and LinuxCNC are all there. As root (LinuxCNC loads modules from its
# own folder only, where the run installs the module); exit 77 (skipped) otherwise.
find_program(TRICEPT_LINUXCNC_EXECUTABLE linuxcnc)
if(TARGET tricept_kins AND TARGET tricept_python AND TRICEPT_LINUXCNC_EXECUTABLE)
  add_test(NAME linuxcnc_run COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/linuxcnc/test_linuxcnc_run.py
           ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/linuxcnc-work)
  set_tests_properties(linuxcnc_run PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RESOURCE_LOCK linuxcnc)
endif()
