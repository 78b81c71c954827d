# tricept_kins: the LinuxCNC kinematics module (tricept_kins.cpp), built when LinuxCNC's headers
# are found (Debian 12: linuxcnc-uspace-dev). The flags are those of a LinuxCNC user-space (uspace)
# module; it is loaded into rtapi_app by `loadrt tricept_kins config=FILE` ([KINS] KINEMATICS).
find_path(TRICEPT_LINUXCNC_INCLUDE_DIR kinematics.h PATHS /usr/include/linuxcnc /usr/local/include/linuxcnc NO_DEFAULT_PATH)
# AUTO (the default) decides at every configure, so that a build configured before LinuxCNC was
# installed gains the module when it is reconfigured after.
set(TRICEPT_WITH_LINUXCNC AUTO CACHE STRING "Build the LinuxCNC kinematics module tricept_kins: ON, OFF, or AUTO (when LinuxCNC's headers are found)")
set_property(CACHE TRICEPT_WITH_LINUXCNC PROPERTY STRINGS AUTO ON OFF)
if(TRICEPT_WITH_LINUXCNC STREQUAL "AUTO")
  set(with_linuxcnc ${TRICEPT_LINUXCNC_INCLUDE_DIR})
else()
  set(with_linuxcnc ${TRICEPT_WITH_LINUXCNC})
endif()
if(NOT with_linuxcnc)
  message(STATUS "LinuxCNC module: not built (TRICEPT_WITH_LINUXCNC=${TRICEPT_WITH_LINUXCNC}; Debian: apt-get install linuxcnc-uspace-dev)")
  return()
endif()
if(NOT TRICEPT_LINUXCNC_INCLUDE_DIR)
  message(FATAL_ERROR "TRICEPT_WITH_LINUXCNC: kinematics.h not found (Debian: apt-get install linuxcnc-uspace-dev)")
endif()
add_library(tricept_kins MODULE tricept_kins.cpp)
set_target_properties(tricept_kins PROPERTIES PREFIX "" OUTPUT_NAME tricept_kins
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/linuxcnc)
target_include_directories(tricept_kins SYSTEM PRIVATE ${TRICEPT_LINUXCNC_INCLUDE_DIR})
target_compile_definitions(tricept_kins PRIVATE USPACE RTAPI _GNU_SOURCE realtime __MODULE__ SIM)
target_link_libraries(tricept_kins PRIVATE tricept_io tricept_kinematics)
target_compile_options(tricept_kins PRIVATE -Wall -Wextra -Werror=format)
# Only LinuxCNC's symbols are exported (tricept_kins.map); the static libraries' stay local.
target_link_options(tricept_kins PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/tricept_kins.map -Wl,--exclude-libs,ALL)
set_property(TARGET tricept_kins APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tricept_kins.map)
# Where LinuxCNC loads modules from: lib/linuxcnc/modules under the prefix (with the prefix /usr,
# Debian's /usr/lib/linuxcnc/modules; under another prefix, name the file's path in the INI).
set(TRICEPT_LINUXCNC_MODULE_DIR lib/linuxcnc/modules CACHE STRING "Where cmake --install puts tricept_kins.so (relative: under CMAKE_INSTALL_PREFIX)")
install(TARGETS tricept_kins LIBRARY DESTINATION ${TRICEPT_LINUXCNC_MODULE_DIR})
message(STATUS "LinuxCNC module: tricept_kins (${TRICEPT_LINUXCNC_INCLUDE_DIR})")
