# HJC_SANITIZE=ON: every target is built with AddressSanitizer and UBSan
# (compile and link: -fsanitize=address,undefined -fno-omit-frame-pointer
# -fno-sanitize-recover=undefined), and the tests run under them with the
# environment below, set on every test (ctest alone runs them so):
#
#   ASAN_OPTIONS   abort_on_error=1: a finding aborts the process (SIGABRT),
#                  so a test that expects `hjc` to exit 1 cannot mistake
#                  ASan's own exit status for hjc's; detect_leaks=1 (LSan)
#   LSAN_OPTIONS   suppressions=cmake/lsan.supp: leaks inside third-party
#                  libraries (Open MPI, its plugins, HDF5's MPI layer), never
#                  hjc code
#   UBSAN_OPTIONS  print_stacktrace=1, abort_on_error=1 (every check is
#                  fatal: -fno-sanitize-recover)
#
# The tests that run ranks of mpirun (HJC_MPI_TEST_ENVIRONMENT) add
# fast_unwind_on_malloc=0: Open MPI's libraries have no frame pointers, so
# the fast unwinder stops at their first frame and a leak's stack would not
# show that it was allocated inside them (the suppressions match a
# library's frame anywhere in the stack).
#
# The Python tests run /usr/bin/python3, which is not instrumented: the
# module's ASan runtime must come first, so they preload it (LD_PRELOAD,
# HJC_PYTHON_TEST_ENVIRONMENT) and leave leak checks out (the interpreter
# frees little at exit). The C++ runtime is preloaded after it: ASan's
# interceptor of __cxa_throw finds the real one when ASan starts, and the
# interpreter loads libstdc++ only with the module, so without it the first
# exception the module throws aborts the process.
#
# The libraries are static: a program that links a sanitized hjc links the
# runtimes too (hjc_sanitize_interface: the exported hjc::hjc carries the
# link flag; HJC_PC_SANITIZE: hjc.pc's Libs).
set(HJC_TEST_ENVIRONMENT "")
set(HJC_MPI_TEST_ENVIRONMENT "")
set(HJC_PYTHON_TEST_ENVIRONMENT "")
set(HJC_PC_SANITIZE "")
if(HJC_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HJC_SANITIZE needs GCC or Clang (-fsanitize=address,undefined), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  set(HJC_PC_SANITIZE " -fsanitize=address,undefined")
  set(hjc_lsan_supp "${PROJECT_SOURCE_DIR}/cmake/lsan.supp")
  set(hjc_ubsan "UBSAN_OPTIONS=print_stacktrace=1:abort_on_error=1:halt_on_error=1")
  set(hjc_lsan "LSAN_OPTIONS=suppressions=${hjc_lsan_supp}:print_suppressions=0")
  set(HJC_TEST_ENVIRONMENT "ASAN_OPTIONS=abort_on_error=1:detect_leaks=1" "${hjc_lsan}" "${hjc_ubsan}")
  set(HJC_MPI_TEST_ENVIRONMENT "ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:fast_unwind_on_malloc=0" "${hjc_lsan}"
      "${hjc_ubsan}")
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE hjc_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
  get_filename_component(hjc_libasan "${hjc_libasan}" REALPATH)
  if(NOT EXISTS "${hjc_libasan}")
    message(FATAL_ERROR "HJC_SANITIZE: the compiler names no ASan runtime (-print-file-name=libasan.so: '${hjc_libasan}')")
  endif()
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE hjc_libstdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
  get_filename_component(hjc_libstdcxx "${hjc_libstdcxx}" REALPATH)
  set(hjc_preload "${hjc_libasan}")
  if(EXISTS "${hjc_libstdcxx}")
    string(APPEND hjc_preload " ${hjc_libstdcxx}")
  endif()
  set(HJC_PYTHON_TEST_ENVIRONMENT
    "LD_PRELOAD=${hjc_preload}"
    "ASAN_OPTIONS=abort_on_error=1:detect_leaks=0"
    "${hjc_ubsan}")
  message(STATUS "hjc: AddressSanitizer + UBSan (tests: ${HJC_TEST_ENVIRONMENT}; Python tests preload ${hjc_preload})")
endif()

# hjc_sanitize_interface(<target>): programs linking <target> (installed or
# not) link the sanitizer runtimes too.
function(hjc_sanitize_interface target)
  if(HJC_SANITIZE)
    target_link_options(${target} INTERFACE -fsanitize=address,undefined)
  endif()
endfunction()

# hjc_test_environment([MPI] <tests...>): the sanitized tests' environment
# appended to these tests' own (nothing without HJC_SANITIZE; MPI: the one
# of tests that run mpirun). For the tests added with add_test in the
# calling directory; hjc_add_gtest sets HJC_TEST_ENVIRONMENT on the tests it
# discovers (tests/mpi/ sets it to HJC_MPI_TEST_ENVIRONMENT for its own).
function(hjc_test_environment)
  set(environment ${HJC_TEST_ENVIRONMENT})
  set(tests ${ARGN})
  list(GET tests 0 first)
  if(first STREQUAL "MPI")
    list(REMOVE_AT tests 0)
    set(environment ${HJC_MPI_TEST_ENVIRONMENT})
  endif()
  if(environment AND tests)
    set_property(TEST ${tests} APPEND PROPERTY ENVIRONMENT ${environment})
  endif()
endfunction()
