hjc_add_gtest(test_source LABELS unit SOURCES test_source.cpp LIBS hjc::grammar)
hjc_add_gtest(test_memory LABELS unit SOURCES test_memory.cpp LIBS hjc::runtime)
hjc_add_gtest(test_interpolate LABELS unit SOURCES test_interpolate.cpp LIBS hjc::runtime)
hjc_add_gtest(test_io_hdf5 LABELS unit SOURCES test_io_hdf5.cpp LIBS hjc::runtime)
