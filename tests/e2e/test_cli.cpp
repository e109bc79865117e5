// End to end through the `hjc` executable: compile, eval, the .h5 file, and
// failures that must leave no file behind.
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// here, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "run.hpp"

#include "hjc/hjc.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include <sys/stat.h>

#include <cstring>

#include <fstream>

#include <optional>

#include <csignal>
#include <chrono>
#include <thread>
#include <pty.h>
#include <unistd.h>

using namespace hjc::test;

namespace {

/// Compiles specs/line.stl once per spec name and test program run. CTest
/// runs every test in its own process, in parallel: the directory is the
/// test's own.
fs::path compiled_line(const std::string& spec) {
  static std::map<std::string, fs::path> done;
  if (auto it = done.find(spec); it != done.end()) return it->second;
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = scratch_dir("line_" + spec + "_" + info->test_suite_name() + "_" + info->name());
  auto out = dir / (spec + ".h5");
  auto r = run_hjc("compile '" + spec_path("line.stl") + "' --spec " + spec + " -o '" + out.string() + "' --threads 2",
                   dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::exists(out)) << r.err;
  done[spec] = out;
  return out;
}

}  // namespace

// Paper Counter-Example 1 (specs/line.stl): V_GRA(-2, 0) = 1, V_reach = V_terminal = -1.
TEST(CliCounterExample1, GraIsOne) {
  auto j = eval_json(compiled_line("gra"), "x=-2", scratch_dir("ce1_gra_eval"));
  EXPECT_NEAR(j["value"].get<double>(), 1.0, 0.02);
  EXPECT_TRUE(j["satisfiable"].get<bool>());
  EXPECT_EQ(j["time"].get<double>(), 0.0);
  EXPECT_EQ(j["point"]["x"].get<double>(), -2.0);
}

TEST(CliCounterExample1, ReachIsMinusOne) {
  auto j = eval_json(compiled_line("reach"), "x=-2", scratch_dir("ce1_reach_eval"));
  EXPECT_NEAR(j["value"].get<double>(), -1.0, 0.02);
  EXPECT_FALSE(j["satisfiable"].get<bool>());
}

TEST(CliCounterExample1, TerminalOnlyIsMinusOne) {
  auto j = eval_json(compiled_line("terminal_only"), "x=-2", scratch_dir("ce1_terminal_eval"));
  EXPECT_NEAR(j["value"].get<double>(), -1.0, 0.02);
  EXPECT_FALSE(j["satisfiable"].get<bool>());
}

TEST(CliEval, TextOutputGivesValueVerdictAndGradient) {
  auto dir = scratch_dir("eval_text");
  auto r = run_hjc("eval '" + compiled_line("gra").string() + "' --at x=-2", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("V = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("satisfiable"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dV/dx"), std::string::npos) << r.out;
}

TEST(CliEval, ClearErrorsOutsideTheGridAndForUnknownNames) {
  auto dir = scratch_dir("eval_errors");
  const std::string f = "'" + compiled_line("gra").string() + "'";
  auto r = run_hjc("eval " + f + " --at x=7", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("x = 7 is outside the grid"), std::string::npos) << r.err;
  r = run_hjc("eval " + f + " --at y=0", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("unknown state 'y'"), std::string::npos) << r.err;
  r = run_hjc("eval " + f + " --at x=abc", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("not a finite number"), std::string::npos) << r.err;
  r = run_hjc("eval '" + (dir / "missing.h5").string() + "' --at x=0", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
}

// The file holds what the issue lists, read back in C++ and with h5py.
TEST(CliValueFile, HoldsGridAnswerStagesAndMetadata) {
  auto file = compiled_line("gra");
  auto vf = hjc::rt::read_value_file(file.string());
  ASSERT_EQ(vf.axes.size(), 1u);
  EXPECT_EQ(vf.axes[0].name, "x");
  EXPECT_EQ(vf.axes[0].nodes, 1201u);
  EXPECT_DOUBLE_EQ(vf.axes[0].lo, -6.0);
  EXPECT_DOUBLE_EQ(vf.axes[0].hi, 6.0);
  EXPECT_EQ(vf.answer.values.size(), 1201u);
  EXPECT_EQ(vf.spec_name, "gra");
  EXPECT_EQ(vf.spec_text, slurp(spec_path("line.stl")));
  EXPECT_EQ(vf.hjc_version, hjc::version_string());
  auto plan = nlohmann::json::parse(vf.plan_json);
  EXPECT_TRUE(plan.contains("stages")) << vf.plan_json;
  auto settings = nlohmann::json::parse(vf.settings_json);
  EXPECT_EQ(settings["scheme"], "weno5");
  EXPECT_EQ(settings["rk"], 3);
  EXPECT_EQ(settings["threads"], 2);
  EXPECT_FALSE(vf.any_bound);
  ASSERT_FALSE(vf.stages.empty());
  for (const auto& st : vf.stages) {
    ASSERT_FALSE(st.snapshots.empty()) << st.name;
    EXPECT_DOUBLE_EQ(st.snapshots.front().time, st.t0) << st.name;
    for (const auto& sn : st.snapshots) EXPECT_EQ(sn.values.size(), 1201u);
  }
  auto dir = scratch_dir("value_file_python");
  std::string cmd = python3() + " '" + std::string(HJC_SOURCE_DIR) + "/tests/e2e/check_compiled.py' '" +
                    file.string() + "' >'" + (dir / "py.txt").string() + "' 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(dir / "py.txt");
}

TEST(CliCompile, DefaultOutputGoesNextToTheSpec) {
  auto dir = scratch_dir("default_output");
  fs::copy_file(spec_path("line.stl"), dir / "line.stl");
  auto r = run_hjc("compile '" + (dir / "line.stl").string() + "' --spec reach --nodes 301", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "line.h5"));
  EXPECT_NE(r.out.find("wrote " + (dir / "line.h5").string()), std::string::npos) << r.out;
}

TEST(CliCompile, QuietPrintsNothingButErrors) {
  auto dir = scratch_dir("quiet");
  auto r = run_hjc("compile '" + spec_path("line.stl") + "' --spec reach --nodes 101 -q -o '" +
                       (dir / "q.h5").string() + "'",
                   dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "q.h5"));
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
}

// Regression: an output time naming a `param` passed `hjc check` but failed
// `hjc compile` ("an output time must be a constant number") while the solve
// block had a constant folder of its own.
TEST(CliCompile, OutputTimeMayNameAParam) {
  auto dir = scratch_dir("param_output_time");
  std::ofstream(dir / "parm.stl") << "system line {\n  param T = 2\n  state { x in [-2, 2] nodes 41 }\n"
                                     "  control u in [-1, 1]\n  dynamics { x' = u }\n}\n"
                                     "pred p = 1 - abs(x)\nspec s = F[0,2] p\n"
                                     "solve s {\n  output \"parm.h5\" at 0, T\n}\n";
  const std::string spec = "'" + (dir / "parm.stl").string() + "'";
  auto r = run_hjc("check " + spec, dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  r = run_hjc("compile " + spec + " --threads 2", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  auto sol = hjc::Solution::load((dir / "parm.h5").string());
  EXPECT_EQ(sol.data().output_times, (std::vector<double>{0.0, 2.0}));
}

// The library's compile() is the CLI's equal: a program of under 30 lines
// with <hjc/hjc.hpp> alone (mini_compile.cpp) writes the same answer and
// the same summary as `hjc compile`.
TEST(CliCompile, ALibraryProgramDoesWhatHjcCompileDoes) {
  auto dir = scratch_dir("mini_compile");
  fs::copy_file(spec_path("line.stl"), dir / "line.stl");
  const std::string spec = "'" + (dir / "line.stl").string() + "'";
  auto cli = run_hjc("compile " + spec + " --spec gra --threads 2 -o '" + (dir / "cli.h5").string() + "'", dir);
  ASSERT_EQ(cli.rc, 0) << cli.err;
  const std::string cmd = std::string("'") + MINI_COMPILE_EXE + "' " + spec + " gra >'" + (dir / "mini.txt").string() +
                          "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir / "mini.txt");
  const std::string mini = slurp(dir / "mini.txt");
  const auto line = cli.err.substr(cli.err.find("V(., 0) in"));
  EXPECT_EQ(mini, line.substr(0, line.find('\n') + 1) + "wrote " + (dir / "line.h5").string() + "\n");
  auto a = hjc::Solution::load((dir / "cli.h5").string()), b = hjc::Solution::load((dir / "line.h5").string());
  EXPECT_EQ(a.data().answer.values, b.data().answer.values);
}

TEST(CliCompile, SeveralSpecsNeedSpec) {
  auto dir = scratch_dir("needs_spec");
  auto r = run_hjc("compile '" + spec_path("line.stl") + "' -o '" + (dir / "x.h5").string() + "'", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--spec"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.h5"));
}

// `-o ""` names no file; it must not mean the default path next to the spec.
TEST(CliCompile, AnEmptyOutputPathIsRefused) {
  auto dir = scratch_dir("empty_output");
  fs::copy_file(spec_path("line.stl"), dir / "line.stl");
  auto r = run_hjc("compile '" + (dir / "line.stl").string() + "' --spec gra -o ''", dir);
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("hjc compile: error: --output: an empty path names no file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "line.h5"));
  r = run_hjc("simulate '" + (dir / "line.h5").string() + "' --from x=0 -o ''", dir);
  EXPECT_NE(r.err.find("--output: an empty path names no file"), std::string::npos) << r.err;
}

// What sits at the output path (runtime/io/output_target.hpp): a device,
// a FIFO or a folder is never replaced; a read-only file only with
// --force; a symbolic link is written through and stays a link.
TEST(CliCompile, TheOutputPathsOccupantIsRespected) {
  auto dir = scratch_dir("output_target");
  const std::string spec = "'" + spec_path("line.stl") + "' --spec gra --threads 1";
  // a device
  auto r = run_hjc("compile " + spec + " -o /dev/null", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("/dev/null is a character device: it is not replaced"), std::string::npos) << r.err;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  // a FIFO (a reader would block on it) and a folder, for plot and simulate too
  const auto fifo = dir / "pipe.png";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  r = run_hjc("compile " + spec + " -o '" + (dir / "v.h5").string() + "'", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  r = run_hjc("plot '" + (dir / "v.h5").string() + "' -o '" + fifo.string() + "'", dir);
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("pipe.png is a FIFO: it is not replaced"), std::string::npos) << r.err;
  fs::create_directories(dir / "folder.csv");
  r = run_hjc("simulate '" + (dir / "v.h5").string() + "' --from x=-2 -o '" + (dir / "folder.csv").string() + "'", dir);
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("folder.csv is a directory: it is not replaced"), std::string::npos) << r.err;
  // a read-only file: kept, unless --force
  const auto ro = dir / "ro.h5";
  { std::ofstream(ro) << "read-only"; }
  fs::permissions(ro, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  r = run_hjc("compile " + spec + " -o '" + ro.string() + "'", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("ro.h5 is read-only: it is not replaced (--force replaces it)"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(ro), "read-only");
  r = run_hjc("compile " + spec + " -o '" + ro.string() + "' --force", dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NO_THROW((void)hjc::Solution::load(ro.string()));
  // a link: written through, the link kept
  const auto real = dir / "real.h5", link = dir / "link.h5";
  { std::ofstream(real) << "old"; }
  fs::create_symlink(real, link);
  r = run_hjc("compile " + spec + " -o '" + link.string() + "'", dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_NO_THROW((void)hjc::Solution::load(real.string()));
}

// Off a terminal (a log, a batch job) the progress is a line every few
// seconds: stage, share done, time left (HJC_PROGRESS_SECONDS; default 5).
TEST(CliCompile, ProgressOffATerminalIsALineEverySoOften) {
  auto dir = scratch_dir("progress_log");
  ::setenv("HJC_PROGRESS_SECONDS", "0.02", 1);
  auto r = run_hjc("compile '" + spec_path("drone.stl") + "' --nodes 201 --threads 1 -o '" + (dir / "d.h5").string() + "'",
                   dir);
  ::unsetenv("HJC_PROGRESS_SECONDS");
  ASSERT_EQ(r.rc, 0) << r.err;
  std::size_t lines = 0;
  for (std::size_t at = r.err.find("% of the solve done"); at != std::string::npos;
       at = r.err.find("% of the solve done", at + 1))
    ++lines;
  EXPECT_GE(lines, 2u) << r.err;
  EXPECT_NE(r.err.find("left\n"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("\r"), std::string::npos) << "a terminal's bar in a log";
  // the default: a short compile logs no progress line, only its stages
  r = run_hjc("compile '" + spec_path("line.stl") + "' --spec gra -o '" + (dir / "l.h5").string() + "'", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err.find("% of the solve done"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stage 1/1 t in [0, 4]"), std::string::npos) << r.err;
}

// A time no stage holds is said for what it is (past the horizon, before
// the start), not "compile with --every", which would not help.
TEST(CliEval, TimesOutsideTheHorizonSayWhy) {
  auto dir = scratch_dir("eval_horizon");
  const auto out = dir / "d.h5";
  ASSERT_EQ(run_hjc("compile '" + spec_path("drone.stl") + "' --nodes 31 -q -o '" + out.string() + "'", dir).rc, 0);
  auto r = run_hjc("eval '" + out.string() + "' --at px=1,py=1 --time 50", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("t = 50 is past the spec's horizon: V is defined on [0, 10]"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--every"), std::string::npos) << r.err;
  r = run_hjc("eval '" + out.string() + "' --at px=1,py=1 --time -1", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("t = -1 is before the spec's start (t = 0)"), std::string::npos) << r.err;
}

// `compile --json`: the summary as one JSON object on stdout, its figures
// those of the file it wrote.
TEST(CliCompile, JsonSummaryMatchesTheFile) {
  auto dir = scratch_dir("compile_json");
  const auto out = dir / "d.h5";
  auto r = run_hjc("compile '" + spec_path("drone.stl") + "' --nodes 31 -q --json -o '" + out.string() + "'", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto sol = hjc::Solution::load(out.string());
  const auto& V = sol.data().answer.values;
  EXPECT_EQ(j["file"], out.string());
  EXPECT_EQ(j["spec"], "comm_or_land");
  EXPECT_EQ(j["nodes"].get<std::size_t>(), 31u * 31u);
  EXPECT_EQ(j["v_min"].get<double>(), *std::min_element(V.begin(), V.end()));
  EXPECT_EQ(j["v_max"].get<double>(), *std::max_element(V.begin(), V.end()));
  EXPECT_EQ(j["file_bytes"].get<std::uintmax_t>(), fs::file_size(out));
  std::size_t arrays = 1;  // V(., 0) and every stage's snapshots
  for (const auto& st : sol.data().stages) arrays += st.snapshots.size();
  EXPECT_EQ(j["value_arrays"].get<std::size_t>(), arrays);
  EXPECT_GT(j["steps"].get<std::size_t>(), 0u);
  EXPECT_EQ(j["solver_memory"]["bytes_per_node"]["values"].get<double>(), 24.0);
  EXPECT_EQ(j["ranks"], 1);
}

TEST(CliCompile, MaxMemoryRefusesBeforeAllocatingAndNamesTheFigure) {
  auto dir = scratch_dir("max_memory");
  const auto start = std::chrono::steady_clock::now();
  // 100000 x 100000 doubles is 80 GB per array: refused at once, not after trying.
  auto r = run_hjc("compile '" + spec_path("drone.stl") + "' --nodes 100000 --max-memory 512M -o '" +
                       (dir / "big.h5").string() + "'",
                   dir);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("needs about"), std::string::npos) << r.err;
  // 9 arrays of 80 GB: V(., 0) and the stage's V(., t0) kept, V and its 3 RK
  // buffers, the scratch and the tubes; the snapshots go to the file as they come
  EXPECT_NE(r.err.find("670.55 GiB"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("snapshots"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("512.00 MiB"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
  EXPECT_LT(secs, 5.0);
  EXPECT_FALSE(fs::exists(dir / "big.h5"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 2);  // stdout.txt, stderr.txt
}

TEST(CliCompile, UnwritableOutputIsAClearErrorBeforeSolving) {
  auto dir = scratch_dir("unwritable");
  auto r = run_hjc("compile '" + spec_path("line.stl") + "' --spec gra -o /nonexistent-hjc-dir/x.h5", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("/nonexistent-hjc-dir"), std::string::npos) << r.err;
}

TEST(CliCompile, BadOptionsAreUsageOrInputErrors) {
  auto dir = scratch_dir("bad_options");
  const std::string spec = "'" + spec_path("line.stl") + "' --spec gra -o '" + (dir / "x.h5").string() + "' ";
  EXPECT_EQ(run_hjc("compile " + spec + "--scheme weno7", dir).rc, 2);
  EXPECT_EQ(run_hjc("compile " + spec + "--rk 4", dir).rc, 2);
  auto r = run_hjc("compile " + spec + "--nodes q=10", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("unknown state 'q'"), std::string::npos) << r.err;
  r = run_hjc("compile " + spec + "--max-memory lots", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
  // --ranks-per-axis: not a list of counts, the wrong number of them, or a product that is not the rank count
  r = run_hjc("compile " + spec + "--ranks-per-axis 2x", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--ranks-per-axis: '2x' is not a list of rank counts"), std::string::npos) << r.err;
  r = run_hjc("compile " + spec + "--ranks-per-axis 1,1", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--ranks-per-axis: 2 counts for a 1-D grid"), std::string::npos) << r.err;
  r = run_hjc("compile " + spec + "--ranks-per-axis 2", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("multiply to 2, but 1 rank runs (mpirun -n 2 runs as many)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.h5"));
}

TEST(CliCompile, NumericalFailureLeavesNoFile) {
  auto dir = scratch_dir("nan_failure");
  // log of a negative number: the dynamics are NaN on half the grid (a predicate that is would be
  // refused before solving, at the spec text: test_cli_mistakes.cpp)
  std::ofstream(dir / "bad.stl") << "system s {\n  state { x in [-1, 1] nodes 51 }\n  control u in [-1, 1]\n"
                                    "  disturbance d in [0, 0]\n  dynamics { x' = u + d + log(x) }\n}\n"
                                    "pred p = x\nspec s = F[0,1] p\n";
  auto r = run_hjc("compile '" + (dir / "bad.stl").string() + "' -o '" + (dir / "bad.h5").string() + "'", dir);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("not written"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "bad.h5"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".bad.h5.tmp"), std::string::npos) << e.path();
}

namespace {

/// Starts a compile of the drone at 601^2 on one thread (several seconds
/// even on a fast machine, so that `sig` arrives mid-solve, while the file
/// is being written), sends `sig` after a second and, when `kill_after` is
/// set, SIGKILL that long after it. Returns the wait status; `dir` holds
/// an older drone.h5 to keep.
int compile_and_signal(const fs::path& dir, int sig, std::optional<std::chrono::milliseconds> kill_after = {}) {
  const auto out = dir / "drone.h5";
  { std::ofstream(out) << "an older file"; }
  pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    std::freopen((dir / "stderr.txt").c_str(), "w", stderr);
    std::freopen((dir / "stdout.txt").c_str(), "w", stdout);
    execl(HJC_EXE, HJC_EXE, "compile", spec_path("drone.stl").c_str(), "--nodes", "601", "--threads", "1", "-o",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const auto sent = std::chrono::steady_clock::now();
  kill(pid, sig);
  if (kill_after) {
    std::this_thread::sleep_for(*kill_after);
    kill(pid, SIGKILL);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count(), 5.0);
  return status;
}

void expect_only_the_older_file(const fs::path& dir) {
  EXPECT_EQ(slurp(dir / "drone.h5"), "an older file");
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace

// Ctrl-C, and what `timeout`, batch schedulers and a closing terminal send,
// stop the solve between steps: exit 130, "interrupted", no file.
TEST(CliCompile, CtrlCTermAndHupStopCleanlyAndLeaveNoFile) {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    SCOPED_TRACE(strsignal(sig));
    auto dir = scratch_dir(std::string("signal_") + std::to_string(sig));
    const int status = compile_and_signal(dir, sig);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal instead of stopping cleanly";
    EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(dir / "stderr.txt");
    EXPECT_NE(slurp(dir / "stderr.txt").find("interrupted"), std::string::npos) << slurp(dir / "stderr.txt");
    expect_only_the_older_file(dir);
  }
}

// mpirun ends a job whose rank died with SIGTERM and then SIGKILL: the file
// being written must already be gone when the SIGKILL comes.
TEST(CliCompile, TermThenKillLeavesNoTemporaryFile) {
  auto dir = scratch_dir("term_kill");
  const int status = compile_and_signal(dir, SIGTERM, std::chrono::milliseconds(100));
  EXPECT_TRUE(WIFSIGNALED(status) || WIFEXITED(status));
  expect_only_the_older_file(dir);
}

// The drone example at a coarse grid: `hjc eval` agrees with the library.
TEST(CliDrone, EvalAgreesWithTheLibrary) {
  auto dir = scratch_dir("drone");
  const auto out = dir / "drone.h5";
  auto r = run_hjc("compile '" + spec_path("drone.stl") + "' --nodes 41 --threads 2 -o '" + out.string() + "'", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("node updates/s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("V > 0 on"), std::string::npos) << r.err;

  auto model = hjc::build_model(hjc::parse_file(spec_path("drone.stl")).take());
  auto plan = hjc::plan(model, "comm_or_land");
  hjc::SolveOptions opts;
  opts.threads = 1;  // a different thread count: results must not depend on it
  opts.nodes = 41;
  auto sol = hjc::solve(model, plan, opts);
  auto loaded = hjc::Solution::load(out.string());
  for (auto [px, py] : std::vector<std::pair<double, double>>{{-5, 0}, {0, 0}, {3.3, 4.1}, {7, -2}, {-11.9, 11.9}}) {
    const std::string point = "px=" + std::to_string(px) + ",py=" + std::to_string(py);
    auto j = eval_json(out, point, dir);
    const double lib = sol.value({px, py}, 0.0);
    EXPECT_NEAR(j["value"].get<double>(), lib, 1e-12) << point;
    EXPECT_NEAR(loaded.value({px, py}), lib, 1e-12) << point;
    EXPECT_EQ(j["satisfiable"].get<bool>(), lib > 0) << point;
    auto g = sol.gradient({px, py});
    EXPECT_NEAR(j["gradient"]["px"].get<double>(), g[0], 1e-9) << point;
    // The output times of the solve block are stored and readable.
    auto j5 = eval_json(out, point, dir, "--time 5");
    EXPECT_NEAR(j5["value"].get<double>(), sol.value({px, py}, 5.0), 1e-12) << point;
  }
}

// A spec outside the exact rules: refused with the reason, or planned as a
// sound under-approximation on request and labelled so in the file and by eval.
TEST(CliCompile, BoundUnderIsOfferedOnlyOnRequestAndLabelled) {
  auto dir = scratch_dir("bound");
  std::ofstream(dir / "bound.stl") << "system line {\n  state { x in [-6, 6] nodes 241 }\n  control u in [-1, 1]\n"
                                      "  disturbance d in [-0.5, 0.5]\n  dynamics { x' = u + d }\n}\n"
                                      "pred q1 = 5 - x\npred q2 = x + 5\npred r1 = 0.5 - abs(x - 3)\n"
                                      "pred r2 = 0.5 - abs(x + 3)\nspec two_ways = (q1 U[0,4] r1) | (q2 U[0,3] r2)\n";
  const auto out = dir / "bound.h5";
  auto r = run_hjc("compile '" + (dir / "bound.stl").string() + "' -o '" + out.string() + "'", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("not exactly decomposable"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bound.stl:11:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  r = run_hjc("compile '" + (dir / "bound.stl").string() + "' -o '" + out.string() + "' --bound under", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("under-approximation"), std::string::npos) << r.err;
  auto vf = hjc::rt::read_value_file(out.string());
  EXPECT_TRUE(vf.any_bound);
  auto j = eval_json(out, "x=0", dir);
  EXPECT_TRUE(j["bound"].get<bool>());
  if (j["value"].get<double>() <= 0) {
    EXPECT_EQ(j["verdict"], "unknown");
  }
}

// On a terminal, stderr gets a redrawn progress bar (stage k/n, time, steps,
// rate, ETA); elsewhere (the tests above) one line per stage.
TEST(CliCompile, ProgressBarOnATerminal) {
  auto dir = scratch_dir("tty");
  const auto out = dir / "drone.h5";
  int master = -1;
  pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(HJC_EXE, HJC_EXE, "compile", spec_path("drone.stl").c_str(), "--nodes", "161", "--threads", "1", "-o",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::string text;
  char buf[4096];
  for (;;) {
    ssize_t n = read(master, buf, sizeof buf);
    if (n <= 0) break;  // EIO once the child has exited
    text.append(buf, static_cast<std::size_t>(n));
  }
  int status = 0;
  waitpid(pid, &status, 0);
  close(master);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << text;
  EXPECT_NE(text.find("\r\033[Kstage 1/1 ["), std::string::npos) << text;
  EXPECT_NE(text.find("ETA"), std::string::npos) << text;
  EXPECT_NE(text.find("node updates/s"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(out));
}
