# A sanitized build (cmake/HjcSanitize.cmake): the interpreter is not
# instrumented, so the module's ASan runtime is preloaded, without leak checks.
function(python_sanitizer_environment)
  if(HJC_PYTHON_TEST_ENVIRONMENT)
    set_property(TEST ${ARGN} APPEND PROPERTY ENVIRONMENT ${HJC_PYTHON_TEST_ENVIRONMENT})
  endif()
endfunction()

# The Python tests (pytest), one CTest test per file, labels python + e2e.
# Each runs Python3_EXECUTABLE -m pytest against the module in the build tree
# (PYTHONPATH=<build>/python) with the `hjc` executable (HJC_EXE) for the
# comparisons, the source tree (HJC_SOURCE_DIR) for the example specs and a
# scratch folder of its own (HJC_SCRATCH). MPLBACKEND=Agg: headless plots.
file(GLOB test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(file ${test_files})
  get_filename_component(name ${file} NAME_WE)
  set(scratch ${PROJECT_BINARY_DIR}/tests/scratch/python_${name})
  add_test(NAME python_${name}
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file})
  set_tests_properties(python_${name} PROPERTIES
    LABELS "python;e2e"
    TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;HJC_EXE=$<TARGET_FILE:hjc>;HJC_SOURCE_DIR=${PROJECT_SOURCE_DIR};HJC_SCRATCH=${scratch};MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
  python_sanitizer_environment(python_${name})
endforeach()

# The installed package: import hjc from the prefix's site-packages (the
# package tests' install fixture), as the README says.
if(HJC_INSTALL)
  set(prefix ${PROJECT_BINARY_DIR}/tests/package/prefix)
  add_test(NAME python_installed_import
    COMMAND ${Python3_EXECUTABLE} -c
      "import hjc, sys; assert hjc.__file__.startswith(sys.argv[1]), hjc.__file__; print(hjc.__version__, hjc.__file__)"
      ${prefix}/${HJC_PYTHON_INSTALL_DIR}
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(python_installed_import PROPERTIES
    LABELS "python;package"
    FIXTURES_REQUIRED hjc_installed
    ENVIRONMENT "PYTHONPATH=${prefix}/${HJC_PYTHON_INSTALL_DIR}")
  python_sanitizer_environment(python_installed_import)
endif()
