hjc_add_gtest(test_source LABELS unit SOURCES test_source.cpp LIBS hjc::grammar)
hjc_add_gtest(test_memory LABELS unit SOURCES test_memory.cpp LIBS hjc::runtime)
