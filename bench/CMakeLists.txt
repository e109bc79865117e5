# hjc benchmarks (Google Benchmark); see README.md in this folder.
# hjc-bench is built by default and never run by the tests.
add_executable(hjc-bench hjc_bench.cpp estimate_bench.cpp)
target_link_libraries(hjc-bench PRIVATE hjc::runtime hjc::compiler benchmark::benchmark)
hjc_set_warnings(hjc-bench)
# hjc-accuracy: the convergence study of docs/accuracy.md (scripts/accuracy_study.sh)
add_executable(hjc-accuracy accuracy_study.cpp)
target_link_libraries(hjc-accuracy PRIVATE hjc::hjc)
target_compile_definitions(hjc-accuracy PRIVATE HJC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hjc_set_warnings(hjc-accuracy)
