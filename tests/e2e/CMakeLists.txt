# End-to-end tests: the `hjc` executable and the library on whole specs.
hjc_add_gtest(test_e2e_cli LABELS e2e SOURCES test_cli.cpp LIBS hjc::hjc)
hjc_add_gtest(test_e2e_example2 LABELS e2e SOURCES test_example2.cpp LIBS hjc::hjc)
hjc_add_gtest(test_e2e_warehouse_story LABELS e2e SOURCES test_warehouse_story.cpp LIBS hjc::hjc)
