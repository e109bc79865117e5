# The `hjc` executable: one command per file (cmd_<name>.cpp), on top of the
# whole library (hjc::hjc), the behaviour (simulate, certify, monitor) and,
# when built, the plots. `hjc plot` is its own program, hjc-plot, the only
# one that links PLplot (cmd_plot_launch.cpp hands the command over), so
# that the other commands do not load PLplot and its ten libraries.
# What both programs share: the commands' common code and the process's setup.
add_library(hjc_cli_common OBJECT command.cpp launch.cpp point_args.cpp process.cpp)
target_link_libraries(hjc_cli_common PUBLIC hjc::hjc hjc::compiler CLI11::CLI11)
if(HJC_WITH_MPI)
  target_link_libraries(hjc_cli_common PUBLIC hjc::mpi)  # mpirun -n P hjc compile (cli/launch.cpp)
endif()
hjc_set_warnings(hjc_cli_common)

add_executable(hjc
  cmd_bench.cpp
  cmd_certify.cpp
  cmd_check.cpp
  cmd_compile.cpp
  cmd_eval.cpp
  cmd_export.cpp
  cmd_monitor.cpp
  cmd_plan.cpp
  cmd_simulate.cpp
  main.cpp
)
target_link_libraries(hjc PRIVATE hjc_cli_common hjc::hjc hjc::behaviour hjc::compiler CLI11::CLI11)
if(HJC_WITH_MPI)
  target_link_libraries(hjc PRIVATE hjc::mpi)
endif()
# HDF5's static archive, without the S3 driver's libcurl and TLS stack (cmake/HjcHdf5Link.cmake)
hjc_link_static_hdf5(hjc)
hjc_set_warnings(hjc)

if(HJC_PLOT)
  target_sources(hjc PRIVATE cmd_plot_launch.cpp)
  target_compile_definitions(hjc PRIVATE HJC_WITH_PLOT=1)
  add_executable(hjc-plot plot_main.cpp cmd_plot.cpp)
  target_link_libraries(hjc-plot PRIVATE hjc_cli_common hjc::plot hjc::hjc CLI11::CLI11)
  if(HJC_WITH_MPI)
    target_link_libraries(hjc-plot PRIVATE hjc::mpi)
  endif()
  hjc_link_static_hdf5(hjc-plot)
  hjc_set_warnings(hjc-plot)
  add_dependencies(hjc hjc-plot)  # `hjc plot` needs it beside hjc
endif()
