# hjc benchmarks (Google Benchmark); see README.md in this folder.
