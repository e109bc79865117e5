# hjc::compiler: ast::SpecFile -> Model -> Plan, lowering to the runtime, and
# the `hjc` command-line driver.
# version.cpp: the project version and the git commit, remade on every build
# (cmake/HjcVersion.cmake; written only when it changes). Made at configure
# time too, so the file exists before the first build.
set(hjc_version_args
  -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/version.cpp.in
  -DOUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp -DPROJECT_VERSION=${PROJECT_VERSION}
  -P ${PROJECT_SOURCE_DIR}/cmake/HjcVersion.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${hjc_version_args})
add_custom_target(hjc_version_info
  COMMAND ${CMAKE_COMMAND} ${hjc_version_args}
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  VERBATIM)

add_library(hjc_compiler
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  api.cpp
  build_model.cpp
  build_model_expressions.cpp
  build_model_formulas.cpp
  build_model_shapes.cpp
  compile.cpp
  constant.cpp
  field.cpp
  reasons.cpp
  lower.cpp
  memory_budget.cpp
  model.cpp
  model_analysis.cpp
  model_formula.cpp
  model_print.cpp
  plan.cpp
  lemma2.cpp
  plan_builder.cpp
  planner.cpp
  slices.cpp
  memory_chain.cpp
  simplify.cpp
  solution.cpp
  solution_control.cpp
  solve_plan.cpp
  solve_block.cpp
  validate.cpp
  validate_expressions.cpp
  validate_formulas.cpp
  validate_names.cpp
  validate_solve.cpp
  validate_system.cpp
)
add_library(hjc::compiler ALIAS hjc_compiler)
add_dependencies(hjc_compiler hjc_version_info)
target_include_directories(hjc_compiler PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hjc>)
target_link_libraries(hjc_compiler PUBLIC hjc::grammar hjc::runtime fmt::fmt nlohmann_json::nlohmann_json)
target_link_libraries(hjc_compiler PUBLIC Eigen3::Eigen)  # Solution::gradient/control
hjc_set_warnings(hjc_compiler)

add_executable(hjc
  cli/cmd_bench.cpp
  cli/cmd_certify.cpp
  cli/cmd_check.cpp
  cli/cmd_compile.cpp
  cli/cmd_eval.cpp
  cli/cmd_monitor.cpp
  cli/cmd_plan.cpp
  cli/cmd_simulate.cpp
  cli/point_args.cpp
  cli/main.cpp
)
target_link_libraries(hjc PRIVATE hjc::behaviour hjc::compiler CLI11::CLI11)
if(HJC_PLOT)
  target_sources(hjc PRIVATE cli/cmd_plot.cpp)
  target_link_libraries(hjc PRIVATE hjc::plot)
  target_compile_definitions(hjc PRIVATE HJC_WITH_PLOT=1)
endif()
hjc_set_warnings(hjc)
