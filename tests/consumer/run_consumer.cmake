# Installs the build tree into WORK_DIR/prefix, then builds and runs tests/consumer against it.
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/consumer -B ${WORK_DIR}/build -G ${GENERATOR}
                        -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                        -DCMAKE_CXX_COMPILER=${CXX} "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer failed: ${rc}")
endif()
foreach(program controller analysis)
  execute_process(COMMAND ${WORK_DIR}/build/${program} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the consumer's ${program} failed: ${rc}")
  endif()
endforeach()
# The controller's translation unit, by the compiler's own dependency list (the depfile CMake has
# it write with -MD; Ninja keeps it in its own log, read back with `ninja -t deps`):
# tricept/kinematics.hpp reaches Eigen and no Ceres header.
if(GENERATOR MATCHES "Ninja")
  set(depfile "ninja -t deps CMakeFiles/controller.dir/controller.cpp.o")
  execute_process(COMMAND ninja -C ${WORK_DIR}/build -t deps CMakeFiles/controller.dir/controller.cpp.o
                  OUTPUT_VARIABLE deps RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR deps STREQUAL "")
    message(FATAL_ERROR "ninja has no dependency list of controller.cpp")
  endif()
else()
  file(GLOB_RECURSE depfiles ${WORK_DIR}/build/CMakeFiles/controller.dir/*.o.d)
  if(NOT depfiles)
    message(FATAL_ERROR "no dependency file of controller.cpp was written")
  endif()
  list(GET depfiles 0 depfile)
  file(READ ${depfile} deps)
endif()
if(NOT deps MATCHES "tricept/kinematics\\.hpp" OR NOT deps MATCHES "Eigen/Core")
  message(FATAL_ERROR "${depfile} does not list tricept/kinematics.hpp and Eigen/Core: not a dependency list")
endif()
foreach(forbidden "ceres/" "tricept/autodiff/" "tricept/certify/")
  string(FIND "${deps}" "${forbidden}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "controller.cpp reaches ${forbidden} through tricept/kinematics.hpp (see ${depfile})")
  endif()
endforeach()
message(STATUS "controller.cpp: tricept/kinematics.hpp reaches no Ceres header (${depfile})")
# The installed tool works from any folder with its built-in config.
execute_process(COMMAND ${WORK_DIR}/prefix/bin/tricept-unc point 2 0 685 --json
                WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the installed tricept-unc failed: ${rc}")
endif()
# The installed Python package imports from the install prefix and computes.
if(PYTHON)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${WORK_DIR}/prefix/${PYTHON_DIR} ${PYTHON} -c
                    "import tricept, sys; assert tricept.__file__.startswith(sys.argv[1]), tricept.__file__; print(tricept.Machine.paper().uncertainty([2, 0, 685]).status)"
                    ${WORK_DIR}/prefix
                  WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the installed Python package failed: ${rc}")
  endif()
endif()
