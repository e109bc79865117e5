# The Python module `hjc` (HJC_PYTHON, see the top-level CMakeLists.txt): the
# pybind11 extension hjc._hjc over hjc::hjc and the package's __init__.py,
# laid out as <build>/python/hjc/ (PYTHONPATH=<build>/python imports it) and
# installed to the prefix's site-packages (HJC_PYTHON_INSTALL_DIR).
#
# The interpreter: Python3_EXECUTABLE, by default Debian's /usr/bin/python3
# where it exists, which is the one python3-numpy, python3-pybind11 and
# python3-pytest install into (a python3 earlier on PATH, e.g. pyenv's,
# would get a module it cannot import numpy with).
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for" FORCE)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  set(why "Python 3 headers (python3-dev) or pybind11 (pybind11-dev) not found")
  if(HJC_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "HJC_PYTHON=ON: ${why}; scripts/install-deps.sh installs them")
  endif()
  message(STATUS "hjc: the Python module is not built: ${why} (scripts/install-deps.sh installs them)")
  return()
endif()
message(STATUS "hjc: Python module for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, pybind11 ${pybind11_VERSION})")

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/hjc)
# NO_EXTRAS: no LTO or stripping (the library is built without LTO); hidden
# visibility as pybind11 recommends.
pybind11_add_module(hjc_python MODULE NO_EXTRAS
  src/module.cpp
  src/errors.cpp
  src/front.cpp
  src/solution.cpp
  src/compile.cpp
  src/behaviour.cpp)
target_link_libraries(hjc_python PRIVATE hjc::hjc)
set_target_properties(hjc_python PROPERTIES
  OUTPUT_NAME _hjc
  LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
hjc_set_warnings(hjc_python)

# The pure-Python part, copied next to the module on every build.
add_custom_command(OUTPUT ${package_dir}/__init__.py
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/hjc/__init__.py ${package_dir}/__init__.py
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hjc/__init__.py
  VERBATIM)
add_custom_target(hjc_python_package ALL DEPENDS ${package_dir}/__init__.py)
add_dependencies(hjc_python hjc_python_package)

# site-packages under the install prefix, relative to it, as this Python
# names it for a prefix install (Debian's python3.11: lib/python3.11/site-packages).
if(NOT DEFINED HJC_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
      "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', vars={'base': '', 'platbase': ''}).lstrip('/'))"
    OUTPUT_VARIABLE site OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR site STREQUAL "")
    set(site "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
  endif()
  set(HJC_PYTHON_INSTALL_DIR "${site}" CACHE STRING "Where `cmake --install` puts the Python package hjc, relative to the prefix")
endif()
if(HJC_INSTALL)
  install(TARGETS hjc_python LIBRARY DESTINATION ${HJC_PYTHON_INSTALL_DIR}/hjc)
  install(FILES hjc/__init__.py DESTINATION ${HJC_PYTHON_INSTALL_DIR}/hjc)
endif()

if(HJC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
