// What goes wrong under mpirun ends cleanly: a clear error, a non-zero exit,
// no output file (nor a temporary one) and an older file of the same name
// left as it was, and no rank left running.
#include "mpirun.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>

namespace hjc::test {
namespace {

namespace fs = std::filesystem;

/// An older file at `path`, to be left intact.
void older_file(const fs::path& path) {
  std::ofstream(path) << "an older file";
}

/// The older file is as it was, and nothing else is in its folder.
void expect_untouched(const fs::path& path) {
  std::ifstream in(path);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "an older file") << path;
  for (const auto& e : fs::directory_iterator(path.parent_path()))
    EXPECT_TRUE(e.path() == path || e.path().extension() == ".log") << "left behind: " << e.path();
}

/// No process still has the output path on its command line.
void expect_no_rank_left(const fs::path& out) {
  // "[v].h5" matches v.h5 but not the pattern itself, in pgrep's own shell
  const std::string name = out.filename().string();
  const std::string pattern = (out.parent_path() / ("[" + name.substr(0, 1) + "]" + name.substr(1))).string();
  for (int i = 0; i < 50; ++i) {
    if (shell("pgrep -f " + quoted(pattern)).exit_code != 0) return;
    shell("sleep 0.1");
  }
  ADD_FAILURE() << "processes still running: " << shell("pgrep -af " + quoted(pattern)).output;
}

TEST(MpiFaults, MpiFailingToStart) {
  const auto dir = scratch("fault-start");
  const fs::path out = dir / "v.h5";
  older_file(out);
  // a transport that does not exist: MPI_Init fails on every rank
  const ShellRun r = shell("timeout 120 " + std::string(HJC_MPIRUN) + " --oversubscribe -n 2 --mca pml no_such_pml " +
                      quoted(HJC_EXE) + " compile " + quoted(spec("drone")) + " -o " + quoted(out.string()) + " -q");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.exit_code, 124) << "hung\n" << r.output;
  // Open MPI names what it could not open; under load its own help-message
  // relay sometimes fails first (ORTE_ERROR_LOG ... show_help.c: seen in 2
  // of about 15 parallel suite runs), and then it says that instead
  EXPECT_TRUE(r.output.find("pml") != std::string::npos || r.output.find("ORTE_ERROR_LOG") != std::string::npos)
      << r.output;
  expect_untouched(out);
  expect_no_rank_left(out);
}

// The error estimate is one process's (docs/accuracy.md, section 7): under
// mpirun it is refused, saying so, before any file is written.
TEST(MpiFaults, TheErrorEstimateIsRefused) {
  const auto dir = scratch("fault-error-estimate");
  const fs::path out = dir / "v.h5";
  older_file(out);
  const ShellRun r = shell("timeout 120 " + mpirun(2, "compile " + quoted(spec("drone")) + " -o " +
                                                          quoted(out.string()) + " -q --error-estimate"));
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.exit_code, 124) << "hung\n" << r.output;
  EXPECT_NE(r.output.find("the error estimate (--error-estimate, `error estimate`) is not available in a distributed "
                          "solve"),
            std::string::npos)
      << r.output;
  expect_untouched(out);
  expect_no_rank_left(out);
}

TEST(MpiFaults, ARankKilledMidSolve) {
  const auto dir = scratch("fault-kill");
  const fs::path out = dir / "v.h5", log = dir / "run.log";
  older_file(out);
  // the warehouse at its own grid solves for many seconds; rank 1 is killed after one
  const std::string run = mpirun(2, "compile " + quoted(spec("warehouse")) + " -o " + quoted(out.string()) + " --threads 1");
  const ShellRun r = shell("(" + run + " > " + quoted(log.string()) + " 2>&1 & m=$!; sleep 1.5; "
                      "victim=$(pgrep -P $m -f " + quoted(out.string()) + " | tail -1); kill -9 $victim; "
                      "timeout 60 tail --pid=$m -f /dev/null; wait $m; echo exit=$?)");
  EXPECT_NE(r.output.find("exit="), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("exit=0"), std::string::npos) << r.output;
  const ShellRun text = shell("cat " + quoted(log.string()));
  EXPECT_NE(text.output.find("Killed"), std::string::npos) << text.output;  // mpirun: a rank exited on signal 9
  expect_untouched(out);
  expect_no_rank_left(out);
}

TEST(MpiFaults, AFullDiskDuringTheParallelWrite) {
  const auto dir = scratch("fault-disk");
  const fs::path out = dir / "v.h5";
  older_file(out);
  // a file size limit of 1 MB on the ranks (the drone's file is 4.7 MB): the
  // write meets EFBIG, as on a full disk
  const ShellRun r = shell("timeout 120 " + std::string(HJC_MPIRUN) + " --oversubscribe -n 2 bash -c " +
                      quoted("ulimit -f 1000; exec '" + std::string(HJC_EXE) + "' compile '" + spec("drone") + "' -o '" +
                             out.string() + "' -q --threads 1"));
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.exit_code, 124) << "hung\n" << r.output;
  EXPECT_NE(r.output.find("File too large; " + out.string() + " was not written"), std::string::npos) << r.output;
  expect_untouched(out);
  expect_no_rank_left(out);
}

TEST(MpiFaults, ARankFailingAloneEndsTheJob) {
  // a NaN in a coefficient near the upper end of x only: rank 1's box has
  // it, rank 0's does not and waits for rank 1 in the solve; rank 1 (whose
  // output is otherwise kept aside) reports the node as the whole grid
  // numbers it and, after its grace period, ends the job
  const auto dir = scratch("fault-alone");
  const fs::path out = dir / "v.h5", spec_file = dir / "nan.stl";
  std::ofstream(spec_file) << "system s {\n  state { x in [-1, 1] nodes 41; y in [-1, 1] nodes 21 }\n"
                              "  control u in [-1, 1]\n  disturbance d in [-0.1, 0.1]\n"
                              "  dynamics { x' = u + d; y' = sqrt(0.875 - x) }\n}\n"
                              "pred goal = 0.2 - abs(x)\nspec reach = F[0,1] goal\n";
  older_file(out);
  const ShellRun r = shell("timeout 120 " + mpirun(2, "compile " + quoted(spec_file.string()) + " -o " +
                                                        quoted(out.string()) + " -q --ranks-per-axis 2,1"));
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.exit_code, 124) << "hung\n" << r.output;
  // x = 0.9 is node 38 of 41 (the first past 0.875); the coefficient reads
  // x alone, so the message names its node along x
  EXPECT_NE(r.output.find("f0[1] is nan at x=0.9 (node 38 of 41 along x); " + out.string() + " was not written"),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("failed while the others were still solving"), std::string::npos) << r.output;
  // the whole output holds the error once: rank 0 has nothing to say
  EXPECT_EQ(r.output.find("hjc compile: error"), r.output.rfind("hjc compile: error")) << r.output;
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_TRUE(e.path() == out || e.path() == spec_file) << "left behind: " << e.path();
  std::ifstream in(out);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "an older file");
  expect_no_rank_left(out);
}

TEST(MpiFaults, MemoryIsEstimatedPerRankAndRefusedAlike) {
  const auto dir = scratch("fault-memory");
  const fs::path out = dir / "v.h5";
  older_file(out);
  const std::string args = "compile " + quoted(spec("warehouse")) + " -o " + quoted(out.string()) + " --max-memory 10M";
  const ShellRun one = shell(hjc(args));
  const ShellRun two = shell("timeout 120 " + mpirun(2, args));
  EXPECT_EQ(one.exit_code, 1) << one.output;
  EXPECT_NE(two.exit_code, 0) << two.output;
  // one rank's box with its halos: less than the whole grid's need, and said per rank
  EXPECT_EQ(one.output.find("per rank"), std::string::npos) << one.output;
  EXPECT_NE(two.output.find("MiB per rank on a 41 x 21 x 41 x 21 grid"), std::string::npos) << two.output;
  EXPECT_NE(two.output.find("or split it over more ranks (mpirun -n P"), std::string::npos) << two.output;
  EXPECT_EQ(two.output.find("hjc compile: error"), two.output.rfind("hjc compile: error")) << "said once\n" << two.output;
  expect_untouched(out);
  expect_no_rank_left(out);
}

TEST(MpiFaults, CtrlCStopsEveryRank) {
  const auto dir = scratch("fault-ctrl-c");
  const fs::path out = dir / "v.h5", log = dir / "run.log";
  older_file(out);
  // Ctrl-C on a terminal signals the whole foreground process group: mpirun and its ranks
  const std::string run = mpirun(2, "compile " + quoted(spec("warehouse")) + " -o " + quoted(out.string()) + " --threads 1");
  const auto start = std::chrono::steady_clock::now();
  const ShellRun r = shell("(setsid sh -c " + quoted("exec " + run + " > '" + log.string() + "' 2>&1") +
                      " & s=$!; sleep 1.5; /bin/kill -s INT -- -$s; timeout 60 tail --pid=$s -f /dev/null; wait $s; "
                      "echo exit=$?)");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_NE(r.output.find("exit="), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("exit=0"), std::string::npos) << r.output << shell("cat " + quoted(log.string())).output;
  EXPECT_LT(seconds, 30) << "the ranks did not stop promptly";
  expect_untouched(out);
  expect_no_rank_left(out);
}

}  // namespace
}  // namespace hjc::test
