# Writes compiler/version.cpp from version.cpp.in with the project version and
# the git commit of the source tree. Run by the build on every build (target
# hjc_version_info) so the commit follows the checkout without a reconfigure;
# configure_file rewrites the output only when it changes (nothing rebuilds
# otherwise).
#   cmake -DSOURCE_DIR=<hjc tree> -DIN=<version.cpp.in> -DOUT=<version.cpp>
#         -DPROJECT_VERSION=<x.y.z> -P HjcVersion.cmake
# The commit is the first 12 hex digits of HEAD, "-dirty" appended when
# tracked files differ from it, or "unknown" when the tree is not a git
# checkout of its own (a tarball, or hjc copied into another project).
set(HJC_COMMIT "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" rev-parse --show-toplevel
    RESULT_VARIABLE rc OUTPUT_VARIABLE top OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(rc EQUAL 0)
    file(REAL_PATH "${top}" top)
    file(REAL_PATH "${SOURCE_DIR}" src)
  endif()
  if(rc EQUAL 0 AND top STREQUAL src)
    execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" rev-parse --short=12 HEAD
      RESULT_VARIABLE rc OUTPUT_VARIABLE head OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(rc EQUAL 0 AND head MATCHES "^[0-9a-f]+$")
      set(HJC_COMMIT "${head}")
      execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
        RESULT_VARIABLE rc OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
      if(rc EQUAL 0 AND NOT changes STREQUAL "")
        string(APPEND HJC_COMMIT "-dirty")
      endif()
    endif()
  endif()
endif()
configure_file("${IN}" "${OUT}" @ONLY)
