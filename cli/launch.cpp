// One process or one rank of mpirun (see launch.hpp).
#include "cli/launch.hpp"

#ifdef HJC_WITH_MPI
#include "runtime/mpi/mpi_communicator.hpp"
#endif

#include <fmt/core.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <thread>
#include <unistd.h>

namespace hjc::cli {

namespace {

std::shared_ptr<const rt::Communicator> g_world;

#ifdef HJC_WITH_MPI
std::optional<mpi::Session> g_session;
int g_rank = 0;
int g_size = 1;
int g_stderr = -1;              // the real stderr of a rank other than 0
std::FILE* g_kept = nullptr;    // what it wrote to stderr instead

/// Launched by mpirun (Open MPI, or any PMI/PMIx launcher).
bool under_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

/// Rank > 0: stdout to /dev/null, stderr into a temporary file.
void silence() {
  std::fflush(stdout);
  std::fflush(stderr);
  if (std::FILE* null = std::fopen("/dev/null", "w")) {
    ::dup2(::fileno(null), 1);
    std::fclose(null);
  }
  g_kept = std::tmpfile();
  if (!g_kept) return;
  g_stderr = ::dup(2);
  ::dup2(::fileno(g_kept), 2);
}

/// Rank > 0: what it kept from stderr, to the real stderr.
void show_kept() {
  if (!g_kept || g_stderr < 0) return;
  std::fflush(stderr);
  std::rewind(g_kept);
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, g_kept)) > 0)
    if (::write(g_stderr, buf, n) < 0) break;
}
#endif

}  // namespace

void launch(int* argc, char*** argv) {
#ifdef HJC_WITH_MPI
  if (!under_mpirun()) return;
  g_session.emplace(argc, argv);
  g_rank = g_session->rank();
  g_size = g_session->size();
  g_world = mpi::communicator(MPI_COMM_WORLD);
  if (g_rank != 0) silence();
#else
  (void)argc;
  (void)argv;
#endif
}

std::shared_ptr<const rt::Communicator> world() { return g_world; }

int finish(int code) {
#ifdef HJC_WITH_MPI
  if (!g_session) return code;
  // Agree on the end: a barrier that every rank reaches once its command
  // returned. A rank that failed waits a grace period for the others; if
  // they do not come (they wait for it inside the solve), it ends the job.
  MPI_Request req;
  MPI_Ibarrier(MPI_COMM_WORLD, &req);
  const auto start = std::chrono::steady_clock::now();
  int done = 0;
  while (!done) {
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    if (done) break;
    if (code != 0 && std::chrono::steady_clock::now() - start > std::chrono::seconds(10)) {
      if (g_rank != 0) show_kept();
      std::fflush(stderr);
      const std::string why =
          fmt::format("hjc: rank {} of {} failed while the others were still solving; stopping them all\n", g_rank, g_size);
      if (::write(g_stderr >= 0 ? g_stderr : 2, why.data(), why.size()) < 0) {
        // nothing more to say it with
      }
      MPI_Abort(MPI_COMM_WORLD, code);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  int codes[2] = {code, g_rank == 0 ? code : 0};  // the worst code, and rank 0's
  MPI_Allreduce(MPI_IN_PLACE, codes, 2, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (g_rank != 0 && code != codes[1]) show_kept();  // it ended otherwise than rank 0, which spoke
  g_world.reset();
  g_session.reset();
  return codes[0];
#else
  return code;
#endif
}

std::string mpi_description() {
#ifdef HJC_WITH_MPI
  char version[MPI_MAX_LIBRARY_VERSION_STRING];
  int len = 0;
  MPI_Get_library_version(version, &len);
  std::string v(version, static_cast<std::size_t>(len));
  if (auto comma = v.find(','); comma != std::string::npos) v = v.substr(0, comma);
  return fmt::format("MPI: {} with parallel HDF5; run as mpirun -n P hjc compile ...", v);
#else
  return "MPI: not built in (cmake -DHJC_MPI=ON)";
#endif
}

}  // namespace hjc::cli
