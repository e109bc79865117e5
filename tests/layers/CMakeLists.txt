# The layers over the #include lines (scripts/check_layers.py): the tree has
# no back edge and no include cycle; and the check itself fails on a tree
# made with one of each (run_negative.cmake), so that it can fail.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layers.NoBackEdgeNoCycle
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME Layers.TheCheckFailsOnABackEdgeAndACycle
         COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE} -DSCRIPT=${PROJECT_SOURCE_DIR}/scripts/check_layers.py
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/negative -P ${CMAKE_CURRENT_SOURCE_DIR}/run_negative.cmake)
set_tests_properties(Layers.NoBackEdgeNoCycle Layers.TheCheckFailsOnABackEdgeAndACycle PROPERTIES LABELS unit)
