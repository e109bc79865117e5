# Configures, builds and runs tests/package/consumer. Called by CTest:
#   cmake -DSOURCE=<consumer dir> -DBUILD=<build dir> -DGENERATOR=<gen>
#         [-DPREFIX=<hjc install prefix>] [-DHJC_SOURCE=<hjc tree>]
#         [-DCONSUMER_ARGS=<-D...;...>] [-DSTEPS=configure] [-DLAUNCH=<mpirun;-n;2>] -P run_consumer.cmake
# PREFIX: find_package(hjc) from an installed hjc; HJC_SOURCE: add_subdirectory.
# CONSUMER_ARGS: more cache settings for the consumer (`;`-separated).
# STEPS: which of configure, build, run (default all three).
file(REMOVE_RECURSE "${BUILD}")
set(args -S "${SOURCE}" -B "${BUILD}" -G "${GENERATOR}" -DCMAKE_BUILD_TYPE=Release ${CONSUMER_ARGS})
if(PREFIX)
  list(APPEND args "-DCMAKE_PREFIX_PATH=${PREFIX}")
endif()
if(HJC_SOURCE)
  list(APPEND args "-DHJC_CONSUMER_SOURCE=${HJC_SOURCE}")
endif()
if(NOT STEPS)
  set(STEPS configure build run)
endif()

foreach(step ${STEPS})
  if(step STREQUAL "configure")
    set(cmd "${CMAKE_COMMAND}" ${args})
  elseif(step STREQUAL "build")
    set(cmd "${CMAKE_COMMAND}" --build "${BUILD}")
  else()
    set(cmd ${LAUNCH} "${BUILD}/consumer")  # LAUNCH: e.g. mpirun -n 2
  endif()
  execute_process(COMMAND ${cmd} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer ${step} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "consumer ${step}: ok")
endforeach()
message(STATUS "${out}")
