# hjc::compiler: ast::SpecFile -> Model -> Plan, lowering to the runtime, the
# solve driver and the answer (Solution). The `hjc` executable is in cli/.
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
  settings.cpp
  solve.cpp
  compile.cpp
  solution.cpp
  solution_control.cpp
  estimate/coarse_grid.cpp
  estimate/coarse_solve.cpp
  estimate/error_estimate.cpp
  estimate/morphology.cpp
  estimate/observed_order.cpp
  estimate/slab_estimate.cpp
  model/constant.cpp
  model/model.cpp
  model/model_analysis.cpp
  model/model_formula.cpp
  model/model_print.cpp
  model/solve_block.cpp
  build/build_model.cpp
  build/build_model_expressions.cpp
  build/build_model_formulas.cpp
  build/build_model_shapes.cpp
  build/validate.cpp
  build/validate_expressions.cpp
  build/validate_formulas.cpp
  build/validate_names.cpp
  build/validate_solve.cpp
  build/validate_system.cpp
  plan/lemma2.cpp
  plan/memory_chain.cpp
  plan/plan.cpp
  plan/plan_builder.cpp
  plan/planner.cpp
  plan/unbounded.cpp
  plan/reasons.cpp
  plan/simplify.cpp
  plan/slices.cpp
  lower/field.cpp
  lower/lower.cpp
  lower/memory_budget.cpp
  lower/preflight.cpp
  lower/solve_plan.cpp
  lower/recurrence_clock.cpp
)
add_library(hjc::compiler ALIAS hjc_compiler)
add_dependencies(hjc_compiler hjc_version_info)
target_include_directories(hjc_compiler PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hjc>)
target_link_libraries(hjc_compiler PUBLIC hjc::grammar hjc::runtime fmt::fmt nlohmann_json::nlohmann_json)
target_link_libraries(hjc_compiler PUBLIC Eigen3::Eigen)  # Solution::gradient/control
hjc_set_warnings(hjc_compiler)
# The error estimate's passes over the value arrays (docs/accuracy.md, "What
# it costs"): without trapping math GCC turns their selects (the observed
# order's clamp, the rounding of e to a float32 of 8 bits) into vector
# blends, and the native tuning gives them the machine's widest vectors.
# No contraction, so that every value is what the scalar code computes.
set(hjc_estimate_options -fno-trapping-math -ffp-contract=off -fno-math-errno)
if(HJC_NATIVE)
  list(APPEND hjc_estimate_options -march=native)
endif()
set_source_files_properties(estimate/coarse_grid.cpp estimate/error_estimate.cpp estimate/morphology.cpp
  estimate/observed_order.cpp PROPERTIES COMPILE_OPTIONS "${hjc_estimate_options}")
