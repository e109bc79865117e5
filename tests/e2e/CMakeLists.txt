# End-to-end tests: the `hjc` executable and the library on whole specs.
hjc_add_gtest(test_e2e_cli LABELS e2e SOURCES test_cli.cpp LIBS hjc::hjc)
# mistakes in spec text and on the command line: positioned errors, did-you-means, no crash, hang or file
hjc_add_gtest(test_e2e_cli_mistakes LABELS e2e error SOURCES test_cli_mistakes.cpp LIBS hjc::hjc)
hjc_add_gtest(test_e2e_memory LABELS e2e SOURCES test_memory_cli.cpp LIBS hjc::hjc)
hjc_add_gtest(test_e2e_example2 LABELS e2e SOURCES test_example2.cpp LIBS hjc::hjc)
hjc_add_gtest(test_e2e_docs LABELS e2e SOURCES test_docs.cpp LIBS hjc::hjc)
if(HJC_PLOT)
  target_compile_definitions(test_e2e_docs PRIVATE HJC_WITH_PLOT=1)
endif()
# snapshot rules, compressed value files in both precisions, eval on many points, a full disk
hjc_add_gtest(test_e2e_snapshots LABELS e2e SOURCES test_snapshots.cpp LIBS hjc::hjc)
# the compute precision as a setting: spec, options, CLI, the file (HDF5 itself: an older file without the attribute)
hjc_add_gtest(test_e2e_precision LABELS e2e SOURCES test_precision.cpp LIBS hjc::hjc HDF5::HDF5)
# `hjc export --controller`: the known control of 1-D reach tasks, CSV against HDF5, rows against the in-process
# controller, plans refused, bad arguments and signals leave no file
hjc_add_gtest(test_e2e_export LABELS e2e error SOURCES test_export.cpp LIBS hjc::hjc HDF5::HDF5)
hjc_add_gtest(test_e2e_warehouse_story LABELS e2e SOURCES test_warehouse_story.cpp LIBS hjc::hjc)
# specs/quad6d.stl, 6-D with a periodic axis: check, plan, and a compile at 7 nodes per axis into a 6-D /value
hjc_add_gtest(test_e2e_quad6d LABELS e2e SOURCES test_quad6d.cpp LIBS hjc::hjc HDF5::HDF5)
# a nested target beside an outer G: eval, simulate and certify agree with the sign of V
hjc_add_gtest(test_e2e_nested_under_g LABELS e2e SOURCES test_nested_under_g_cli.cpp LIBS hjc::hjc)
hjc_add_gtest(test_e2e_edges LABELS e2e numerics SOURCES test_edges_and_kinks.cpp LIBS hjc::hjc)
# unbounded windows [a, inf): solved to convergence, against exact 1-D values
hjc_add_gtest(test_e2e_unbounded LABELS e2e SOURCES test_unbounded.cpp LIBS hjc::hjc)
# the same file with the full-size Air3D domain comparisons: V (about 10 s), and its error bars against half the
# spacing (about 2 minutes)
hjc_add_gtest(test_e2e_edges_slow LABELS e2e numerics slow SOURCES test_edges_and_kinks.cpp LIBS hjc::hjc
              FILTER "GridEdges.Air3DMatchesALargerDomain:GridEdges.Air3DErrorBarsAgainstALargerDomain")
target_compile_definitions(test_e2e_edges_slow PRIVATE HJC_EDGES_SLOW=1)

# A program of under 30 lines that does what `hjc compile` does, through
# <hjc/hjc.hpp> alone; test_cli.cpp runs it next to `hjc compile`.
add_executable(mini_compile mini_compile.cpp)
target_link_libraries(mini_compile PRIVATE hjc::hjc)
hjc_set_warnings(mini_compile)
add_dependencies(test_e2e_cli mini_compile)
target_compile_definitions(test_e2e_cli PRIVATE MINI_COMPILE_EXE="$<TARGET_FILE:mini_compile>")
# a solve that writes its file as it goes: the same datasets as a saved one, no snapshot kept, no file when stopped
hjc_add_gtest(test_e2e_streamed_file LABELS e2e SOURCES test_streamed_file.cpp LIBS hjc::hjc)
# the error estimate: calibration against exact solutions, the file's datasets (none without the flag),
# eval's verdicts, certify's margin, the compile summary, the solve block, the refusals
hjc_add_gtest(test_e2e_error_estimate LABELS e2e numerics SOURCES test_error_estimate.cpp LIBS hjc::hjc HDF5::HDF5)
# recurrence G[0,inf) F[0,T] p through a clock, against exact 1-D values
hjc_add_gtest(test_e2e_recurrence LABELS e2e SOURCES test_recurrence.cpp LIBS hjc::hjc)
