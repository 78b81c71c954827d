# The Python module: the package `tricept` (tricept/__init__.py, the stubs) around the compiled
# `tricept._tricept` (module.cpp, pybind11), laid out in the build tree as python/tricept/ so
# that tests import it with PYTHONPATH=<build>/python, and installed into site-packages.
set(TRICEPT_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/tricept)
pybind11_add_module(tricept_python MODULE NO_EXTRAS module.cpp)  # NO_EXTRAS: no LTO (slow to link)
set_target_properties(tricept_python PROPERTIES OUTPUT_NAME _tricept LIBRARY_OUTPUT_DIRECTORY ${TRICEPT_PYTHON_PACKAGE_DIR})
target_link_libraries(tricept_python PRIVATE tricept_app)
target_compile_options(tricept_python PRIVATE -Wall -Wextra)

# The pure-Python files beside the module, copied at build time (an edit is picked up by a build).
set(TRICEPT_PYTHON_FILES tricept/__init__.py tricept/__init__.pyi tricept/py.typed)
set(copied)
foreach(f IN LISTS TRICEPT_PYTHON_FILES)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${PROJECT_BINARY_DIR}/python/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f} VERBATIM)
  list(APPEND copied ${PROJECT_BINARY_DIR}/python/${f})
endforeach()
add_custom_target(tricept_python_files ALL DEPENDS ${copied})
add_dependencies(tricept_python tricept_python_files)

# Installed where this interpreter looks under the install prefix: its own site directory when
# that lies under the prefix (Debian 12 with the default prefix /usr/local:
# lib/python3.11/dist-packages), else the standard lib/pythonX.Y/site-packages (then on
# PYTHONPATH).
execute_process(COMMAND ${Python_EXECUTABLE} -c
  "import sys, sysconfig; p = sysconfig.get_path('platlib'); pre = sys.argv[1].rstrip('/') + '/'; print(p[len(pre):] if p.startswith(pre) else sysconfig.get_path('platlib', 'posix_prefix', vars={'base': '', 'platbase': ''}).lstrip('/'))"
  ${CMAKE_INSTALL_PREFIX}
  OUTPUT_VARIABLE TRICEPT_PYTHON_SITE_DEFAULT OUTPUT_STRIP_TRAILING_WHITESPACE)
set(TRICEPT_PYTHON_INSTALL_DIR ${TRICEPT_PYTHON_SITE_DEFAULT} CACHE STRING
    "Where cmake --install puts the package tricept (relative: under CMAKE_INSTALL_PREFIX)")
install(TARGETS tricept_python LIBRARY DESTINATION ${TRICEPT_PYTHON_INSTALL_DIR}/tricept)
install(FILES ${TRICEPT_PYTHON_FILES} DESTINATION ${TRICEPT_PYTHON_INSTALL_DIR}/tricept)

# design: the NSGA-II module beside _tricept, where the code that loads it looks first.
add_dependencies(tricept_python tricept_nsga2)
add_custom_command(TARGET tricept_python POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:tricept_nsga2> ${TRICEPT_PYTHON_PACKAGE_DIR}/ VERBATIM)
install(TARGETS tricept_nsga2 LIBRARY DESTINATION ${TRICEPT_PYTHON_INSTALL_DIR}/tricept)
