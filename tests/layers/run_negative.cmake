# A tree of four headers: grammar/a.hpp includes compiler/b.hpp (a back
# edge), compiler/c.hpp and compiler/d.hpp include each other (a cycle). The
# check must exit 1 and name both.
file(REMOVE_RECURSE ${WORK})
file(WRITE ${WORK}/grammar/a.hpp "#pragma once\n#include \"compiler/b.hpp\"\n")
file(WRITE ${WORK}/compiler/b.hpp "#pragma once\n")
file(WRITE ${WORK}/compiler/c.hpp "#pragma once\n#include \"compiler/d.hpp\"\n")
file(WRITE ${WORK}/compiler/d.hpp "#pragma once\n#include \"compiler/c.hpp\"\n")
execute_process(COMMAND ${PYTHON} ${SCRIPT} ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "the check passed a tree with a back edge and a cycle (exit ${rc}):\n${out}")
endif()
if(NOT out MATCHES "back edge: grammar/a.hpp \\(layer 0\\) includes compiler/b.hpp")
  message(FATAL_ERROR "no back edge reported:\n${out}")
endif()
if(NOT out MATCHES "include cycle: compiler/c.hpp -> compiler/d.hpp -> compiler/c.hpp")
  message(FATAL_ERROR "no cycle reported:\n${out}")
endif()
