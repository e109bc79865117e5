# The command lines: the CLI's point parser (cli/point_args.cpp, compiled in:
# it is part of the executable, not a library), and the argument errors of
# hjc-accuracy (bench/accuracy_study.cpp: a message and exit 2; the study
# itself is a benchmark and never runs in the tests). The `hjc` commands
# themselves are run whole by e2e/, behaviour/ and grammar/.
hjc_add_gtest(test_point_args LABELS unit error SOURCES test_point_args.cpp ${PROJECT_SOURCE_DIR}/cli/point_args.cpp
              ${PROJECT_SOURCE_DIR}/grammar/suggest.cpp LIBS fmt::fmt)
target_include_directories(test_point_args PRIVATE ${PROJECT_SOURCE_DIR})
if(TARGET hjc-accuracy)
  add_test(NAME accuracy_study.RejectsUnknownPart COMMAND hjc-accuracy disc)
  add_test(NAME accuracy_study.RejectsBadThreads COMMAND hjc-accuracy --threads two)
  set_tests_properties(accuracy_study.RejectsUnknownPart PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "unknown part or option 'disc'")
  set_tests_properties(accuracy_study.RejectsBadThreads PROPERTIES LABELS unit
                       PASS_REGULAR_EXPRESSION "--threads needs a whole number")
  hjc_test_environment(accuracy_study.RejectsUnknownPart accuracy_study.RejectsBadThreads)
endif()
# The executable links HDF5's static archive (cmake/HjcHdf5Link.cmake): it
# loads neither HDF5's shared library nor the S3 driver's libcurl and
# OpenSSL, nor PLplot (hjc-plot draws); the same check on a test program
# that links the shared HDF5 finds them, and on hjc-plot PLplot (the
# negative controls: the check can fail).
if(hjc_hdf5_archive AND TARGET hjc)
  find_program(HJC_LDD ldd)
  if(HJC_LDD)
    add_test(NAME Cli.TheExecutableLoadsNoSharedHdf5NorItsS3LibrariesNorPlplot COMMAND ${HJC_LDD} $<TARGET_FILE:hjc>)
    set_tests_properties(Cli.TheExecutableLoadsNoSharedHdf5NorItsS3LibrariesNorPlplot PROPERTIES LABELS unit
                         PASS_REGULAR_EXPRESSION "libc\\.so" FAIL_REGULAR_EXPRESSION "libhdf5|libcurl|libcrypto|libplplot")
    add_test(NAME Cli.NegativeControlASharedHdf5ProgramLoadsThem COMMAND ${HJC_LDD} $<TARGET_FILE:test_value_file>)
    set_tests_properties(Cli.NegativeControlASharedHdf5ProgramLoadsThem PROPERTIES LABELS unit
                         PASS_REGULAR_EXPRESSION "libcurl")
    if(TARGET hjc-plot)
      add_test(NAME Cli.NegativeControlHjcPlotLoadsPlplot COMMAND ${HJC_LDD} $<TARGET_FILE:hjc-plot>)
      set_tests_properties(Cli.NegativeControlHjcPlotLoadsPlplot PROPERTIES LABELS unit
                           PASS_REGULAR_EXPRESSION "libplplot" FAIL_REGULAR_EXPRESSION "libcurl")
    endif()
  endif()
endif()
# `hjc plot` hands over to hjc-plot beside hjc (cli/cmd_plot_launch.cpp);
# without it, the error names the program it looked for.
if(TARGET hjc-plot)
  add_test(NAME Cli.PlotWithoutHjcPlotBesideSaysWhatItLookedFor
           COMMAND ${CMAKE_COMMAND} -DHJC=$<TARGET_FILE:hjc> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/lonely
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/plot_without_helper.cmake)
  set_tests_properties(Cli.PlotWithoutHjcPlotBesideSaysWhatItLookedFor PROPERTIES LABELS "unit;error")
endif()
