hjc_add_gtest(test_source LABELS unit SOURCES test_source.cpp LIBS hjc::grammar)
# one wording per message: the table of grammar/messages.hpp against the sources
hjc_add_gtest(test_messages LABELS unit SOURCES test_messages.cpp)
hjc_add_gtest(test_memory LABELS unit SOURCES test_memory.cpp LIBS hjc::runtime)
hjc_add_gtest(test_interpolate LABELS unit SOURCES test_interpolate.cpp LIBS hjc::runtime)
# HDF5 itself too: a test removes an attribute to make a file as older versions wrote it
hjc_add_gtest(test_io_hdf5 LABELS unit SOURCES test_io_hdf5.cpp LIBS hjc::runtime HDF5::HDF5)
# hjc-accuracy (bench/accuracy_study.cpp) refuses bad arguments with a message
# and exit 2; the study itself is a benchmark and never runs in the tests
if(TARGET hjc-accuracy)
  add_test(NAME accuracy_study.RejectsUnknownPart COMMAND hjc-accuracy disc)
  add_test(NAME accuracy_study.RejectsBadThreads COMMAND hjc-accuracy --threads two)
  set_tests_properties(accuracy_study.RejectsUnknownPart PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "unknown part or option 'disc'")
  set_tests_properties(accuracy_study.RejectsBadThreads PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "--threads needs a whole number")
endif()
# the CLI's point parser (compiled in: it is part of the executable, not a library)
hjc_add_gtest(test_point_args LABELS unit error SOURCES test_point_args.cpp ${PROJECT_SOURCE_DIR}/cli/point_args.cpp
              LIBS fmt::fmt)
target_include_directories(test_point_args PRIVATE ${PROJECT_SOURCE_DIR})
