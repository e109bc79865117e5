# `hjc plot` where hjc-plot is not beside hjc: a copy of hjc alone in a
# folder must say which program it could not run, and exit 1.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
file(COPY "${HJC}" DESTINATION "${WORK}")
get_filename_component(name "${HJC}" NAME)
execute_process(COMMAND "${WORK}/${name}" plot some.h5 -o some.png RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "exit ${rc}, not 1: ${err}")
endif()
if(NOT err MATCHES "hjc plot: error: cannot run .*/hjc-plot: No such file")
  message(FATAL_ERROR "unexpected message: ${err}")
endif()
