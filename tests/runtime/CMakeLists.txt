# Runtime numerics: kernels vs. literal twins, convergence orders, exact
# solutions, the paper's results (Counter-Example 1, Observation 1,
# Corollary 1), periodic axes, determinism, errors; and the runtime's small
# pieces (byte sizes, interpolation, value files). The problems they solve
# are bench/problems.hpp's (shared with the benchmarks).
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
hjc_add_runtime_test(test_rt_axis_fields LABELS numerics SOURCES test_axis_fields.cpp)
hjc_add_runtime_test(test_rt_sub_fields LABELS numerics unit SOURCES test_sub_fields.cpp)
hjc_add_runtime_test(test_rt_convergence LABELS numerics SOURCES test_convergence.cpp)
hjc_add_runtime_test(test_rt_grid LABELS unit SOURCES test_grid.cpp)
hjc_add_runtime_test(test_rt_edge_bounds LABELS numerics unit SOURCES test_edge_bounds.cpp)
hjc_add_runtime_test(test_rt_local_bounds LABELS numerics unit SOURCES test_local_bounds.cpp)
hjc_add_runtime_test(test_rt_projection LABELS numerics unit SOURCES test_projection.cpp)
hjc_add_runtime_test(test_rt_single_precision LABELS numerics SOURCES test_single_precision.cpp)
# (the two that expect a message of an exception use gmock's ThrowsMessage)
target_link_libraries(test_rt_gra PRIVATE GTest::gmock)
target_link_libraries(test_rt_single_precision PRIVATE GTest::gmock)
target_link_libraries(test_rt_axis_fields PRIVATE GTest::gmock)
target_link_libraries(test_rt_convergence PRIVATE GTest::gmock)
# small pieces: byte sizes and their wording, multilinear interpolation
hjc_add_runtime_test(test_memory LABELS unit SOURCES test_memory.cpp)
hjc_add_runtime_test(test_interpolate LABELS unit SOURCES test_interpolate.cpp)
# .h5 value files: round trips, all or nothing, read from h5py (check_value_file.py;
# it needs HJC_SOURCE_DIR and the scratch dir of hjc_add_gtest); HDF5 itself
# too: a test removes an attribute to make a file as older versions wrote it
hjc_add_gtest(test_decomposition LABELS unit SOURCES test_decomposition.cpp LIBS hjc::runtime)
hjc_add_gtest(test_value_file LABELS unit SOURCES test_value_file.cpp LIBS hjc::runtime HDF5::HDF5)
# the reader against seeded bit flips, truncations and crafted runs of a good file
# the sanitized build (HJC_SANITIZE) runs it 50 times longer: every damaged file's read under ASan and UBSan
hjc_add_gtest(test_value_file_fuzz LABELS unit robustness SOURCES test_value_file_fuzz.cpp LIBS hjc::runtime
              SANITIZED_ENVIRONMENT HJC_FUZZ_ITERATIONS=20000)
# the value files' chunk filter alone (shuffle + deflate on threads), against
# zlib's own inflate; zlib for the test's inflate
hjc_add_runtime_test(test_rt_chunk_filter LABELS unit SOURCES test_chunk_filter.cpp)
target_link_libraries(test_rt_chunk_filter PRIVATE ZLIB::ZLIB)
