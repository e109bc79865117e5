// What `hjc` and hjc-plot share around their commands: the process's setup
// before the command line is read, and the parse with its errors.
#include "cli/command.hpp"
#include "cli/launch.hpp"
#include "runtime/io/value_file.hpp"

#include <fmt/core.h>

#include <csignal>
#include <exception>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace hjc::cli {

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

void set_up_process() {
  tune_allocator();
  rt::skip_hdf5_shutdown_at_exit();  // a damaged file read must not make the exit print HDF5's shutdown loop
  // A file size limit (ulimit -f) is an error of the write that meets it
  // (EFBIG: "File too large", as a full disk), not a signal that kills the
  // process and leaves its temporary file.
  std::signal(SIGXFSZ, SIG_IGN);
  remove_temporaries_on_signals();  // a killed plot or simulate leaves no temporary file
}

int parse_and_run(CLI::App& app, ExitCode& code, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version: printed, exit 0; any other: a usage error, exit 2,
    // worded like every other error (cli/command.hpp: usage_failed)
    if (e.get_exit_code() == 0) return finish(app.exit(e));
    return finish(usage_failed(app, e, argc, argv));
  } catch (const std::exception& e) {  // what a command leaves to main(): a bug in hjc
    fmt::print(stderr, "hjc: internal error: {}\n", e.what());
    return finish(3);
  }
  return finish(code.value);
}

}  // namespace hjc::cli
