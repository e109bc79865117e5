// `hjc`: the command-line driver. A thin client of the library: every
// subcommand is a cmd_<name>.cpp that calls the public API.

#include "cli/command.hpp"
#include "cli/launch.hpp"
#include "compiler/version.hpp"
#include "runtime/io/value_file.hpp"

#include <fmt/core.h>

#include <csignal>
#include <exception>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace {

// A compile allocates its large arrays once and frees its temporaries along
// the way (field evaluation, filtering). glibc maps every block over 128 KiB
// afresh and trims the heap eagerly, so each array's pages were faulted in
// anew (on a virtual machine several microseconds a page): the drone at
// 201^2 took 7,600 faults. Keeping blocks up to 32 MiB in the heap and
// freed memory mapped lets later arrays reuse the pages (5,000 faults,
// about 6% of its wall time). Process-wide, so set by the program, not the
// library.
void tune_allocator() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  tune_allocator();
  hjc::rt::skip_hdf5_shutdown_at_exit();  // a damaged file read must not make the exit print HDF5's shutdown loop
  // A file size limit (ulimit -f) is an error of the write that meets it
  // (EFBIG: "File too large", as a full disk), not a signal that kills the
  // process and leaves its temporary file.
  std::signal(SIGXFSZ, SIG_IGN);
  hjc::cli::remove_temporaries_on_signals();  // a killed plot or simulate leaves no temporary file
  hjc::cli::launch(&argc, &argv);  // a rank of mpirun, or one process
  CLI::App app{"hjc: compile timed STL specifications into Hamilton-Jacobi reachability value functions"};
  app.name("hjc");
  app.set_version_flag("--version", fmt::format("hjc {} (commit {})\n{}", hjc::version_string(), hjc::version_commit(),
                                             hjc::cli::mpi_description()));
  app.require_subcommand(1);

  hjc::cli::ExitCode code;
  hjc::cli::add_bench_command(app, code);
  hjc::cli::add_certify_command(app, code);
  hjc::cli::add_check_command(app, code);
  hjc::cli::add_compile_command(app, code);
  hjc::cli::add_eval_command(app, code);
  hjc::cli::add_export_command(app, code);
  hjc::cli::add_monitor_command(app, code);
  hjc::cli::add_plan_command(app, code);
#ifdef HJC_WITH_PLOT
  hjc::cli::add_plot_command(app, code);
#endif
  hjc::cli::add_simulate_command(app, code);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version: printed, exit 0; any other: a usage error, exit 2,
    // worded like every other error (cli/command.hpp: usage_failed)
    if (e.get_exit_code() == 0) return hjc::cli::finish(app.exit(e));
    return hjc::cli::finish(hjc::cli::usage_failed(app, e, argc, argv));
  } catch (const std::exception& e) {  // what a command leaves to main(): a bug in hjc
    fmt::print(stderr, "hjc: internal error: {}\n", e.what());
    return hjc::cli::finish(3);
  }
  return hjc::cli::finish(code.value);
}
