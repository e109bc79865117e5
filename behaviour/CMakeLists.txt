# hjc::behaviour: what comes after V. Traces, the STL robustness monitor, the
# controller across a plan, closed-loop simulation and certification.
add_library(hjc_behaviour
  certify.cpp
  controller.cpp
  controller_table.cpp
  controller_table_write.cpp
  monitor.cpp
  pwl_signal.cpp
  simulate.cpp
  trace.cpp
)
add_library(hjc::behaviour ALIAS hjc_behaviour)
target_include_directories(hjc_behaviour PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hjc>)
target_link_libraries(hjc_behaviour PUBLIC hjc::compiler fmt::fmt)
hjc_set_warnings(hjc_behaviour)
