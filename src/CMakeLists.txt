find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

# The paper's config, built into the binary so the installed tool works from any folder. Embedded
# at configure time (a change of the file reconfigures): no custom command in tricept_app, so
# that what links it need not wait for it to build (CMAKE_OPTIMIZE_DEPENDENCIES).
set(TRICEPT_EMBED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${TRICEPT_EMBED_DIR})
set(INPUT ${PROJECT_SOURCE_DIR}/data/tricept-paper.yaml)
set(OUTPUT ${TRICEPT_EMBED_DIR}/paper_config_text.hpp)
set(NAME kPaperConfigText)
include(${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${INPUT} ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake)
unset(INPUT)
unset(OUTPUT)
unset(NAME)

# The tool's code above the library (docs/architecture.md), one concern a folder: io/ (config,
# YAML, CSV, G-code, staged and atomic output), design/ (spec, search, checkpoint, MPI), render/
# (HTML, SVG), app/ (each analysis: typed options and a config to its result), report/ (the
# report's sections, a front over app/). The command line (cli/, CLI11), the Python module
# (python/), the tests and the fuzzers link it.
set(TRICEPT_IO_SOURCES io/config.cpp io/errors.cpp io/output.cpp io/sha256.cpp io/path_input.cpp io/measurements.cpp
    io/calibrated_config.cpp io/staging.cpp io/interrupt.cpp io/text.cpp io/process.cpp io/csv.cpp io/program_rewrite.cpp io/tool_table.cpp
    io/stiffness_config.cpp io/history_db.cpp)
set(TRICEPT_DESIGN_SOURCES design/spec.cpp design/eval.cpp design/search.cpp design/mpi.cpp)
set(TRICEPT_RENDER_SOURCES render/html.cpp render/page.cpp)
set(TRICEPT_REPORT_SOURCES report/report.cpp report/machine_section.cpp report/points_section.cpp report/workspace_section.cpp
    report/sweep_section.cpp report/maps_section.cpp report/budget_section.cpp report/mc_section.cpp report/certify_section.cpp
    report/summary_section.cpp report/acceptance_section.cpp report/calibration_section.cpp report/provenance_section.cpp
    report/stiffness_section.cpp report/history_section.cpp)
set(TRICEPT_APP_SOURCES app/options.cpp app/option_text.cpp app/model.cpp app/ik.cpp app/fk.cpp app/point.cpp app/sweep.cpp app/maps.cpp
    app/cube.cpp app/mc.cpp app/budget.cpp app/certify.cpp app/calibrate.cpp app/validate.cpp app/measurement_input.cpp app/simulate.cpp app/plan.cpp app/path.cpp app/compensate.cpp app/iso9283.cpp app/iso230_2.cpp app/iso230_4.cpp app/stiffness.cpp
    app/temperature.cpp app/tool_length.cpp app/design.cpp app/history.cpp app/history_trend.cpp app/history_render.cpp)
# io/ is a library of its own, position-independent, so that the LinuxCNC kinematics module
# (src/linuxcnc) reads a config with it without the analyses above it.
add_library(tricept_io STATIC ${TRICEPT_IO_SOURCES})
target_include_directories(tricept_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${TRICEPT_EMBED_DIR})
target_link_libraries(tricept_io PUBLIC tricept::compiled yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(tricept_io PRIVATE -Wall -Wextra -Werror=format ${TRICEPT_COVERAGE_FLAGS})
# The history database: SQLite always, PostgreSQL (libpq) where it is installed (docs/history.md).
find_package(SQLite3 REQUIRED)
target_link_libraries(tricept_io PRIVATE SQLite::SQLite3)
find_package(PostgreSQL QUIET)
if(PostgreSQL_FOUND)
  target_link_libraries(tricept_io PRIVATE PostgreSQL::PostgreSQL)
  target_compile_definitions(tricept_io PRIVATE TRICEPT_WITH_POSTGRESQL=1)
  message(STATUS "history: SQLite and PostgreSQL ${PostgreSQL_VERSION_STRING}")
else()
  message(STATUS "history: SQLite only (libpq-dev not found)")
endif()
add_library(tricept_app STATIC ${TRICEPT_DESIGN_SOURCES} ${TRICEPT_RENDER_SOURCES} ${TRICEPT_APP_SOURCES} ${TRICEPT_REPORT_SOURCES})
# Both position-independent (they share one precompiled header; the Python module links them too).
set_target_properties(tricept_io tricept_app PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(tricept_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${TRICEPT_EMBED_DIR})
target_link_libraries(tricept_app PUBLIC tricept_io)
# A printf-style format with the wrong argument (a string_view for %s) is an error: it crashes.
target_compile_options(tricept_app PRIVATE -Wall -Wextra -Werror=format ${TRICEPT_COVERAGE_FLAGS})

# io/, app/ and cli/ at -O2 where a release build is at -O3: they build documents, text and
# tables, and -O3's larger inlining and unrolling there cost compile time for no measurable run
# time (the measurements: docs/benchmarks.md, "Build times"). In a Release build
# the flag comes after the release flags, so it wins whatever they are (the sanitizer stage of
# .ci/run sets -O1; -O0 there compiled in half the time, but these files run Eigen code of their
# own, and the suite under the sanitizers took 390 s instead of 75). "" leaves the release flags
# alone.
# TRICEPT_APP_OPTIMIZATION: cmake/TriceptBuildTuning.cmake.
if(TRICEPT_APP_OPTIMIZATION)
  set(TRICEPT_APP_OPTIMIZATION_FLAGS "$<$<CONFIG:Release>:${TRICEPT_APP_OPTIMIZATION}>")
endif()
target_compile_options(tricept_io PRIVATE ${TRICEPT_APP_OPTIMIZATION_FLAGS})
target_compile_options(tricept_app PRIVATE ${TRICEPT_APP_OPTIMIZATION_FLAGS})

# The command line: CLI11 in cli/cli.cpp alone, main() in cli/main.cpp.
add_library(tricept_cli STATIC cli/cli.cpp)
target_link_libraries(tricept_cli PUBLIC tricept_app CLI11::CLI11)
target_compile_options(tricept_cli PRIVATE -Wall -Wextra -Werror=format ${TRICEPT_COVERAGE_FLAGS} ${TRICEPT_APP_OPTIMIZATION_FLAGS})
# cli.cpp at -O0: it binds the options from their field lists (app/option_fields.hpp) and parses
# argv once; the analyses it calls are compiled elsewhere. Its back end's work on the bindings
# (about 170 fields) took most of its compile time at -O2 (docs/benchmarks.md, "Build times").
set_source_files_properties(cli/cli.cpp PROPERTIES COMPILE_OPTIONS "-O0")
# design: NSGA-II with pagmo 2 in a module loaded when `design` runs (libpagmo's start-up costs
# about 60 ms, which every command would pay if tricept-unc linked it): beside tricept-unc in the
# build tree, in LIBDIR/tricept when installed. MPI (optional) in design_mpi.cpp only.
find_package(pagmo 2.18 REQUIRED)
add_library(tricept_nsga2 MODULE design/nsga2.cpp)
target_include_directories(tricept_nsga2 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tricept_nsga2 PRIVATE tricept Pagmo::pagmo)
target_compile_options(tricept_nsga2 PRIVATE -Wall -Wextra)
set_target_properties(tricept_nsga2 PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
install(TARGETS tricept_nsga2 LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/tricept)
file(RELATIVE_PATH TRICEPT_NSGA2_RELATIVE_DIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/tricept)
set_property(SOURCE design/search.cpp APPEND PROPERTY COMPILE_DEFINITIONS TRICEPT_NSGA2_RELATIVE_DIR="${TRICEPT_NSGA2_RELATIVE_DIR}")
target_link_libraries(tricept_app PRIVATE ${CMAKE_DL_LIBS})
find_package(MPI COMPONENTS CXX QUIET)
set(TRICEPT_WITH_MPI_DEFAULT OFF)
if(MPI_CXX_FOUND)
  set(TRICEPT_WITH_MPI_DEFAULT ON)
endif()
option(TRICEPT_WITH_MPI "design: distribute designs over MPI ranks (mpirun -np N tricept-unc design ...)" ${TRICEPT_WITH_MPI_DEFAULT})
if(TRICEPT_WITH_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "TRICEPT_WITH_MPI: MPI not found (Debian: apt-get install libopenmpi-dev openmpi-bin)")
  endif()
  target_link_libraries(tricept_app PRIVATE MPI::MPI_CXX)
  set_source_files_properties(design/mpi.cpp PROPERTIES COMPILE_DEFINITIONS TRICEPT_WITH_MPI)
  message(STATUS "design: MPI ${MPI_CXX_VERSION} (mpiexec: ${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "design: without MPI")
endif()
# The big headers that nearly every file of the CLI parses, precompiled once, by io/ (the
# smaller target): REUSE_FROM makes the reusing target wait for the owner, and with app/ as the
# owner io/ waited for all of app/ and compiled last, alone on one core (docs/benchmarks.md,
# "Build times").
target_precompile_headers(tricept_io PRIVATE <nlohmann/json.hpp> <Eigen/Core> <string> <vector>)
target_precompile_headers(tricept_app REUSE_FROM tricept_io)
# One translation unit for every 11 files of the CLI core: fewer copies of the JSON, YAML and
# Eigen templates to compile (docs/benchmarks.md, "Build times": about half the wall time and CPU
# of the core; 11 rather than 8 since the report's sections and the typed results made 43 files:
# tricept_app 60 s and 107 CPU-s from clean instead of 78 s and 132; 14 saved nothing more). On by
# default; OFF recompiles only the file changed instead of its group when working on one command.
# TRICEPT_CLI_UNITY_BUILD: cmake/TriceptBuildTuning.cmake.
if(TRICEPT_CLI_UNITY_BUILD)
  set_target_properties(tricept_app tricept_io PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 11)
endif()

if(TRICEPT_BUILD_CLI)
  add_executable(tricept-unc cli/main.cpp)
  add_dependencies(tricept-unc tricept_nsga2)
  target_link_libraries(tricept-unc PRIVATE tricept_cli)
  target_compile_options(tricept-unc PRIVATE -Wall -Wextra)
  set_target_properties(tricept-unc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  install(TARGETS tricept-unc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
add_subdirectory(linuxcnc)
