# Builds tests/package/consumer/main.cpp with nothing but pkg-config and the
# compiler, as a Makefile user does, against an installed hjc, and runs it:
#   cmake -DSOURCE=<consumer dir> -DBUILD=<dir> -DPREFIX=<hjc prefix>
#         -DLIBDIR=<libdir, relative> -DCXX=<c++ compiler> -DPKG_CONFIG=<pkg-config>
#         -DVERSION=<hjc version> -P run_pkg_config.cmake
file(REMOVE_RECURSE "${BUILD}")
file(MAKE_DIRECTORY "${BUILD}")
set(ENV{PKG_CONFIG_PATH} "${PREFIX}/${LIBDIR}/pkgconfig")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
    OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${ARGN}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

run("pkg-config --modversion" "${PKG_CONFIG}" --modversion hjc)
if(NOT out STREQUAL VERSION)
  message(FATAL_ERROR "pkg-config --modversion hjc says '${out}', not ${VERSION}")
endif()
run("pkg-config --cflags --libs" "${PKG_CONFIG}" --cflags --libs hjc)
message(STATUS "pkg-config --cflags --libs hjc: ${out}")
separate_arguments(flags UNIX_COMMAND "${out}")
# The prefix is found from the .pc file's place, not from where it was configured.
string(FIND "${out}" "${PREFIX}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the flags do not point into the prefix ${PREFIX}: ${out}")
endif()
run("compile" "${CXX}" -std=c++20 -O1 "${SOURCE}/main.cpp" -o "${BUILD}/consumer" ${flags})
run("run" "${BUILD}/consumer")
message(STATUS "${out}")
