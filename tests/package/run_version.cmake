# `hjc --version` names the version and the commit the binary was built from:
#   cmake -DHJC=<hjc executable> -DVERSION=<x.y.z> -DSOURCE_DIR=<hjc tree> -P run_version.cmake
# The commit is HEAD's (12 hex digits, "-dirty" when tracked files differ) in
# a git checkout, "unknown" outside one (cmake/HjcVersion.cmake).
execute_process(COMMAND "${HJC}" --version RESULT_VARIABLE rc OUTPUT_VARIABLE out OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "hjc --version exited ${rc}")
endif()
string(REPLACE "." "\\." v "${VERSION}")
if(NOT out MATCHES "^hjc ${v} \\(commit ([0-9a-f]+(-dirty)?|unknown)\\)$")
  message(FATAL_ERROR "hjc --version printed '${out}', not 'hjc ${VERSION} (commit <hash>)'")
endif()
set(commit "${CMAKE_MATCH_1}")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" rev-parse --short=12 HEAD
    RESULT_VARIABLE rc OUTPUT_VARIABLE head OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND NOT commit MATCHES "^${head}(-dirty)?$")
    message(FATAL_ERROR "hjc --version names commit ${commit}, the tree is at ${head} (rebuild: the build remakes the version)")
  endif()
endif()
message(STATUS "${out}")
