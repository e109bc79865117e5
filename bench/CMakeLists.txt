# hjc benchmarks (Google Benchmark); see README.md in this folder.
# hjc-bench is built by default and never run by the tests.
add_executable(hjc-bench hjc_bench.cpp)
target_link_libraries(hjc-bench PRIVATE hjc::runtime benchmark::benchmark)
hjc_set_warnings(hjc-bench)
