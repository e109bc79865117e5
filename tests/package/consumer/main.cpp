// A user's program: includes the one public header, compiles a spec given as
// a string (the paper's Counter-Example 1 on a coarse grid) and checks the
// value at x = -2 (exactly 1). Built with HJC_CONSUMER_HDF5 it also uses
// HDF5's C++ API itself, next to hjc.
#include <hjc/hjc.hpp>

#ifdef HJC_CONSUMER_HDF5
#include <H5Cpp.h>
#endif
#ifdef HJC_CONSUMER_MPI
#include <hjc/mpi.hpp>
#endif

#include <cmath>
#include <cstdio>
#include <exception>

constexpr const char* kSpec = R"(
system line {
  state { x in [-6, 6] nodes 241 }
  control     u in [0, 1]
  disturbance d in [-1, 1]
  dynamics { x' = u + d }
}
pred target   = 1 - abs(x)
pred terminal = 1 - x
spec gra = F[0,4] target | F[4,4] terminal
)";

int main(int argc, char** argv) {
#ifdef HJC_CONSUMER_MPI
  hjc::mpi::Session mpi(&argc, &argv);
#else
  (void)argc;
  (void)argv;
#endif
  try {
    hjc::SpecFile ast = hjc::parse_string(kSpec, "consumer.stl");
    hjc::Model model = hjc::build_model(ast);
    hjc::Plan plan = hjc::plan(model, "gra");
    hjc::SolveOptions options{.threads = 2};
#ifdef HJC_CONSUMER_MPI
    // split over the ranks (mpirun -n 2), saved collectively and read back
    options.communicator = hjc::mpi::communicator();
    hjc::Solution split = hjc::solve(model, plan, options);
    const std::string file = "consumer_mpi.h5";
    split.save(file);
    hjc::Solution sol = hjc::Solution::load(file);
    std::printf("rank %d of %d: ", mpi.rank(), mpi.size());
#else
    hjc::Solution sol = hjc::solve(model, plan, options);
#endif
    const double v = sol.value({-2.0}, 0.0);
    std::printf("hjc %s (commit %s): V(-2, 0) = %.4f (%zu stages)\n", hjc::version_string(), hjc::version_commit(), v,
                plan.stages.size());
#ifdef HJC_CONSUMER_HDF5
    unsigned major = 0, minor = 0, release = 0;
    H5::H5Library::getLibVersion(major, minor, release);
    std::printf("and HDF5 %u.%u.%u through its C++ API\n", major, minor, release);
#endif
    return std::abs(v - 1.0) < 0.05 ? 0 : 1;
  } catch (const hjc::DiagnosticError& e) {
    std::fprintf(stderr, "%s", hjc::render(e.diagnostics(), nullptr).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
  }
  return 1;
}
