# Runtime numerics: kernels vs. literal twins, convergence orders, exact
# solutions, the paper's results (Counter-Example 1, Observation 1,
# Corollary 1), periodic axes, determinism, errors.
#
# These link only hjc::runtime (it must not depend on grammar/ or compiler/),
# so they do not wait for the `hjc` executable as hjc_add_gtest does.
function(hjc_add_runtime_test name)
  cmake_parse_arguments(ARG "" "" "LABELS;SOURCES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE hjc::runtime GTest::gtest GTest::gtest_main)
  hjc_set_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

hjc_add_runtime_test(test_rt_derivatives LABELS numerics unit SOURCES test_derivatives.cpp)
hjc_add_runtime_test(test_rt_exact LABELS numerics SOURCES test_exact.cpp)
hjc_add_runtime_test(test_rt_hamiltonian LABELS numerics unit SOURCES test_hamiltonian.cpp)
hjc_add_runtime_test(test_rt_gra LABELS numerics SOURCES test_gra.cpp)
hjc_add_runtime_test(test_rt_grid LABELS unit SOURCES test_grid.cpp)
hjc_add_runtime_test(test_rt_local_bounds LABELS numerics unit SOURCES test_local_bounds.cpp)
hjc_add_runtime_test(test_rt_projection LABELS numerics unit SOURCES test_projection.cpp)
hjc_add_runtime_test(test_rt_single_precision LABELS numerics SOURCES test_single_precision.cpp)
