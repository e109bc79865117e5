// Mistakes in spec text and on the command line, through the `hjc`
// executable: each gets a message that says what is wrong, where
// (file:line:column for the spec text), and what was probably meant; none
// crashes, hangs or writes a file.
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// here, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "run.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <utility>

using namespace hjc::test;

namespace {

/// A 1-D system (x in [-1, 1], 21 nodes) with the given parameter lines,
/// predicates p (from `target`) and q, and the spec `a`.
std::string spec_text(const std::string& params, const std::string& target, const std::string& spec) {
  return "system s {\n" + params +
         "  state { x in [-1, 1] nodes 21 }\n"
         "  control u in [-1, 1]\n"
         "  disturbance d in [-0.1, 0.1]\n"
         "  dynamics { x' = u + d }\n"
         "}\n"
         "pred p = " + target + "\n"
         "pred q = 0.9 - abs(x)\n"
         "spec a = " + spec + "\n";
}

fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return dir / name;
}

std::string shell_arg(const fs::path& p) { return "'" + p.string() + "'"; }

bool has(const RunResult& r, const std::string& text) { return r.err.find(text) != std::string::npos; }

}  // namespace

// A parameter function that calls itself overflowed the stack in every
// command; now one positioned error, from check, plan, compile and monitor.
TEST(CliMistakes, RecursiveParameterIsAPositionedErrorInEveryCommand) {
  auto dir = scratch_dir("mistakes_recursion");
  const auto spec = write(dir, "rec.stl",
                          spec_text("  param f(t) = g(t)\n  param g(t) = f(t)\n", "0.5 - abs(x) + f(t)", "F[0,1] p"));
  write(dir, "trace.csv", "t,x\n0,0\n1,0.5\n");
  for (const std::string& cmd :
       {"check " + shell_arg(spec), "plan " + shell_arg(spec), "compile " + shell_arg(spec) + " -o " + shell_arg(dir / "rec.h5"),
        "monitor " + shell_arg(spec) + " " + shell_arg(dir / "trace.csv")}) {
    auto r = run_hjc(cmd, dir);
    EXPECT_EQ(r.rc, 1) << cmd << "\n" << r.err;
    EXPECT_TRUE(has(r, "rec.stl:2:16: error: parameter function 'f' calls itself: f -> g -> f")) << cmd << "\n" << r.err;
    EXPECT_TRUE(has(r, "rec.stl:3:16: note: 'g' refers to 'f' here")) << cmd << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "rec.h5"));
}

// The same spec read back from a value file's stored text (simulate,
// certify): the file is a good one whose spec text was replaced.
TEST(CliMistakes, RecursiveParameterInAValueFilesSpecText) {
  auto dir = scratch_dir("mistakes_recursion_file");
  const auto good = write(dir, "good.stl", spec_text("", "0.5 - abs(x)", "F[0,1] p"));
  auto r = run_hjc("compile " + shell_arg(good) + " -o " + shell_arg(dir / "v.h5") + " -q", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string bad = spec_text("  param f(t) = f(t)\n", "0.5 - abs(x) + f(t)", "F[0,1] p");
  write(dir, "bad.txt", bad);
  const std::string py = "import h5py, sys\nf = h5py.File(sys.argv[1], 'r+')\nf.attrs['spec_text'] = open(sys.argv[2]).read()\n";
  write(dir, "rewrite.py", py);
  ASSERT_EQ(std::system((python3() + " " + shell_arg(dir / "rewrite.py") + " " + shell_arg(dir / "v.h5") + " " +
                         shell_arg(dir / "bad.txt"))
                            .c_str()),
            0);
  for (const std::string& cmd : {"simulate " + shell_arg(dir / "v.h5") + " --from x=0",
                                "certify " + shell_arg(dir / "v.h5") + " --samples 4"}) {
    r = run_hjc(cmd, dir);
    EXPECT_EQ(r.rc, 1) << cmd << "\n" << r.err;
    EXPECT_TRUE(has(r, ":2:16: error: parameter function 'f' calls itself: f -> f")) << cmd << "\n" << r.err;
  }
}

// U[0,1e300] looped forever and U[0,1e9] ran for ages: refused at the
// interval by check, plan and compile; check and plan say the step count
// and the time of a spec they accept.
TEST(CliMistakes, HugeHorizonIsRefusedAndStepsAreSaid) {
  auto dir = scratch_dir("mistakes_horizon");
  for (const char* hi : {"1e300", "1e9"}) {
    const auto spec = write(dir, "long.stl", spec_text("", "0.5 - abs(x)", std::string("q U[0,") + hi + "] p"));
    for (const std::string& cmd : {"check " + shell_arg(spec), "plan " + shell_arg(spec),
                                  "compile " + shell_arg(spec) + " -o " + shell_arg(dir / "long.h5")}) {
      auto r = run_hjc(cmd, dir);
      EXPECT_EQ(r.rc, 1) << cmd << "\n" << r.err;
      EXPECT_TRUE(has(r, "long.stl:9:13: error: the interval [0, " + std::string(hi == std::string("1e9") ? "1e+09" : "1e+300") +
                             "] needs at least"))
          << cmd << "\n" << r.err;
      EXPECT_TRUE(has(r, "more than the 1e+07 a solve may take")) << cmd << "\n" << r.err;
    }
    EXPECT_FALSE(fs::exists(dir / "long.h5"));
  }
  const auto spec = write(dir, "short.stl", spec_text("", "0.5 - abs(x)", "q U[0,3] p"));
  auto r = run_hjc("check " + shell_arg(spec), dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("  a: at least 80 time steps on the 21 grid (a CFL step of at most 0.0682 s), under a second "
                       "of solving on "),
            std::string::npos)
      << r.out;
  r = run_hjc("plan " + shell_arg(spec), dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("\nsolve: at least 80 time steps on the 21 grid"), std::string::npos) << r.out;
  // and the compile takes that many
  r = run_hjc("compile " + shell_arg(spec) + " -o " + shell_arg(dir / "short.h5") + " --threads 1", dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(has(r, "a: 1 stage, 80 steps")) << r.err;
}

// 1/(x - x) is +inf everywhere: monitor and simulate refused it, compile
// solved it; now compile refuses it too, at the predicate.
TEST(CliMistakes, PredicateThatIsInfiniteIsRefusedByCompile) {
  auto dir = scratch_dir("mistakes_inf");
  const auto spec = write(dir, "inf.stl", spec_text("", "1/(x-x)", "q U[0,1] p"));
  auto r = run_hjc("compile " + shell_arg(spec) + " -o " + shell_arg(dir / "inf.h5"), dir);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_TRUE(has(r, "inf.stl:7:10: error: predicate 'p' is +inf at every node of the grid: a predicate's value (its "
                     "robustness) must be a finite number"))
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "inf.h5"));
}

// `nodes 2` with WENO5 compiled in silence into nonsense: a warning at the
// node count (the compile goes on).
TEST(CliMistakes, TooFewNodesForTheSchemeWarn) {
  auto dir = scratch_dir("mistakes_stencil");
  auto text = spec_text("", "0.5 - abs(x)", "F[0,1] p");
  text.replace(text.find("nodes 21"), 8, "nodes 2");
  const auto spec = write(dir, "coarse.stl", text);
  const std::string warning = "coarse.stl:2:30: warning: state 'x' has 2 nodes, fewer than the 7 the weno5 scheme "
                              "reads around a node (3 on each side)";
  auto r = run_hjc("compile " + shell_arg(spec) + " -o " + shell_arg(dir / "c.h5") + " -q", dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(has(r, warning)) << r.err;
  r = run_hjc("check " + shell_arg(spec), dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(has(r, warning)) << r.err;
  r = run_hjc("compile " + shell_arg(spec) + " -o " + shell_arg(dir / "c.h5") + " -q --nodes 9", dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_FALSE(has(r, "warning")) << r.err;
}

// Typos on the command line: the option meant, and the `hjc CMD: error:`
// every other error has.
TEST(CliMistakes, MistypedOptionsNameTheOneMeant) {
  auto dir = scratch_dir("mistakes_options");
  const std::string spec = shell_arg(spec_path("line.stl")) + " --spec gra -o " + shell_arg(dir / "x.h5") + " ";
  auto r = run_hjc("compile " + spec + "--node 51", dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "hjc compile: error: unknown option --node; did you mean --nodes?\n");
  r = run_hjc("compile " + spec + "--thread 2", dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "hjc compile: error: unknown option --thread; did you mean --threads?\n");
  r = run_hjc("compile " + spec + "--evrey=0.1", dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "hjc compile: error: unknown option --evrey; did you mean --every?\n");
  r = run_hjc("compile " + spec + "--colour blue", dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "hjc compile: error: unknown option --colour (`hjc compile --help` lists the options)\n");
  r = run_hjc("compile " + spec + "--every 0", dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "hjc compile: error: --every: '0' is not a time step > 0 (e.g. --every 0.1)\n");
  r = run_hjc("eval x.h5 --at x=0 --jsn", dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "hjc eval: error: unknown option --jsn; did you mean --json?\n");
  r = run_hjc("comple " + spec, dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "hjc: error: unknown command 'comple'; did you mean 'compile'?\n");
  EXPECT_FALSE(fs::exists(dir / "x.h5"));
}

// --nodes naming an axis twice or nothing, and more threads than cores.
TEST(CliMistakes, GridAndThreadOptions) {
  auto dir = scratch_dir("mistakes_grid");
  const std::string spec = shell_arg(spec_path("line.stl")) + " --spec gra -o " + shell_arg(dir / "x.h5") + " ";
  auto r = run_hjc("compile " + spec + "--nodes x=21,x=31", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(r.err, "hjc compile: error: --nodes: 'x' is given twice\n");
  r = run_hjc("compile " + spec + "--nodes ''", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(r.err,
            "hjc compile: error: --nodes: '' gives no node count (expected N for every axis, or name=N,... per axis)\n");
  EXPECT_FALSE(fs::exists(dir / "x.h5"));
  // (said before any work: here the output cannot be written)
  r = run_hjc("compile " + shell_arg(spec_path("line.stl")) + " --spec gra -o /nonexistent-hjc-dir/x.h5 --threads 1000",
              dir);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_TRUE(has(r, "hjc compile: warning: --threads 1000 is more than this machine's ")) << r.err;
  EXPECT_TRUE(has(r, "cores: the threads beyond them only take turns on a core")) << r.err;
}

// The options of unbounded windows: a number that is not finite and > 0 is
// refused with the option and an example, before any work; so is a
// --duration of simulate and certify that is not a positive time.
TEST(CliMistakes, ConvergenceAndDurationOptionsRefuseBadNumbers) {
  auto dir = scratch_dir("mistakes_converge");
  const auto forever = write(dir, "forever.stl", spec_text("", "0.5 - abs(x)", "G[0, inf) q"));
  const std::string spec = shell_arg(forever) + " -q -o " + shell_arg(dir / "x.h5") + " ";
  const std::pair<const char*, const char*> bad[] = {
      {"--converge 0", "hjc compile: error: --converge: '0' is not a finite number > 0 (e.g. --converge 1e-4)\n"},
      {"--converge abc", "hjc compile: error: --converge: 'abc' is not a finite number > 0 (e.g. --converge 1e-4)\n"},
      {"--converge-window -2",
       "hjc compile: error: --converge-window: '-2' is not a finite number > 0 (e.g. --converge-window 1)\n"},
      {"--converge-max-time 1e400",
       "hjc compile: error: --converge-max-time: '1e400' is not a finite number > 0 (e.g. --converge-max-time 100)\n"},
      {"--converge-band nan",
       "hjc compile: error: --converge-band: 'nan' is not a finite number > 0 (e.g. --converge-band 1)\n"},
  };
  for (const auto& [args, message] : bad) {
    const auto r = run_hjc("compile " + spec + args, dir);
    EXPECT_EQ(r.rc, 2) << args;
    EXPECT_EQ(r.err, message) << args;
    EXPECT_FALSE(fs::exists(dir / "x.h5")) << args;
  }
  // the same spec with good options compiles, and its file then refuses bad durations
  auto r = run_hjc("compile " + spec + "--converge 1e-3 --converge-window 0.5 --converge-max-time 30", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* command : {"simulate", "certify"}) {
    const std::string file = shell_arg(dir / "x.h5");
    const std::string tail = std::string(command) == "simulate" ? " --from x=0 -o " + shell_arg(dir / "t.csv")
                                                                : std::string(" --samples 4");
    r = run_hjc(std::string(command) + " " + file + tail + " --duration 0", dir);
    EXPECT_EQ(r.rc, 2) << r.err;
    EXPECT_EQ(r.err, std::string("hjc ") + command + ": error: --duration: 0 is not a positive time\n");
    r = run_hjc(std::string(command) + " " + file + tail + " --duration inf", dir);
    EXPECT_EQ(r.rc, 2) << r.err;
    EXPECT_EQ(r.err, std::string("hjc ") + command + ": error: --duration: 'inf' is not a finite number\n");
  }
  EXPECT_FALSE(fs::exists(dir / "t.csv"));
}

// `eval --at X=0,V=0` on states x, v: every unknown name, with the state
// in the right case.
TEST(CliMistakes, EvalNamesEveryUnknownStateWithItsCase) {
  auto dir = scratch_dir("mistakes_eval");
  const auto spec = write(dir, "xv.stl",
                          "system s {\n  state {\n    x in [-1, 1] nodes 11\n    v in [-1, 1] nodes 11\n  }\n"
                          "  control u in [-1, 1]\n  dynamics { x' = v\n v' = u }\n}\n"
                          "pred p = 0.5 - abs(x)\nspec a = F[0,0.5] p\n");
  auto r = run_hjc("compile " + shell_arg(spec) + " -o " + shell_arg(dir / "xv.h5") + " -q", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  r = run_hjc("eval " + shell_arg(dir / "xv.h5") + " --at X=0,V=0", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_TRUE(has(r, ": unknown states 'X' (did you mean 'x'?) and 'V' (did you mean 'v'?); state names are "
                     "case-sensitive; the states are x, v\n"))
      << r.err;
  r = run_hjc("simulate " + shell_arg(dir / "xv.h5") + " --from x=0,vel=0", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_TRUE(has(r, "hjc simulate: error: unknown state 'vel'; the states are x, v\n")) << r.err;
}

// --threads and the spec's `threads`: a count past the 1024 hjc starts is
// refused before any work, by name (the spec's at its place); one the
// machine cannot start is an error, not std::terminate, and leaves no file.
// Likewise certify's sample counts past what one run keeps.
TEST(CliMistakes, ThreadAndSampleCountsPastTheLimitsAreRefusedByName) {
  auto dir = scratch_dir("mistakes_threads");
  const auto spec = write(dir, "a.stl", spec_text("", "0.5 - abs(x)", "F[0,1] p"));
  const std::string over = " is more than the 1024 threads hjc starts (this machine has ";
  auto r = run_hjc("compile " + shell_arg(spec) + " -q -o " + shell_arg(dir / "a.h5") + " --threads 5000", dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err.rfind("hjc compile: error: --threads: 5000" + over, 0), 0u) << r.err;
  r = run_hjc("compile " + shell_arg(spec) + " -q -o " + shell_arg(dir / "a.h5") + " --threads 99999999999999999999",
              dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err.rfind("hjc compile: error: --threads: 99999999999999999999" + over, 0), 0u) << r.err;
  r = run_hjc("compile " + shell_arg(spec) + " -q -o " + shell_arg(dir / "a.h5") + " --threads 2x", dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "hjc compile: error: --threads: '2x' is not a thread count (1 or more; 0: the default)\n");
  EXPECT_FALSE(fs::exists(dir / "a.h5"));

  // the spec's setting, at its place
  const auto many = write(dir, "many.stl", spec_text("", "0.5 - abs(x)", "F[0,1] p") + "solve { threads 100000 }\n");
  r = run_hjc("compile " + shell_arg(many) + " -q -o " + shell_arg(dir / "a.h5"), dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_TRUE(has(r, "many.stl:10:17: error: threads 100000" + over)) << r.err;
  EXPECT_FALSE(fs::exists(dir / "a.h5"));

  // the commands that read a file
  r = run_hjc("compile " + shell_arg(spec) + " -q -o " + shell_arg(dir / "a.h5"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::pair<std::string, std::string> readers[] = {
      {"certify", "certify " + shell_arg(dir / "a.h5") + " --samples 4"},
      {"export", "export " + shell_arg(dir / "a.h5") + " --controller -o " + shell_arg(dir / "t.csv")},
      {"bench", "bench --problem drone2d"},
  };
  for (const auto& [name, args] : readers) {
    r = run_hjc(args + " --threads " + (name == "bench" ? "1,5000" : "5000"), dir);
    EXPECT_EQ(r.rc, 2) << name;
    EXPECT_EQ(r.err.rfind("hjc " + name + ": error: --threads: 5000" + over, 0), 0u) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "t.csv"));
  // certify's other counts that would only exhaust memory (std::bad_alloc before)
  r = run_hjc("certify " + shell_arg(dir / "a.h5") + " --samples 99999999999999", dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err,
            "hjc certify: error: --samples: 99999999999999 is more than the 10000000 samples one run keeps (each "
            "sample's result is held until the tally); run it in parts with other seeds\n");
  r = run_hjc("certify " + shell_arg(dir / "a.h5") + " --random 99999999999", dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err,
            "hjc certify: error: --random: 99999999999 is more than the 10000 random disturbances per sample certify "
            "runs (each is one more closed-loop simulation)\n");

#if !defined(__SANITIZE_ADDRESS__)  // (ASan reserves more address space than the limit leaves)
  // 1000 threads' stacks in 400 MiB of address space: the machine refuses one
  for (const std::string& cmd :
       {"compile " + shell_arg(spec) + " -q -o " + shell_arg(dir / "b.h5") + " --threads 1000",
        "export " + shell_arg(dir / "a.h5") + " --controller -o " + shell_arg(dir / "t.csv") + " --threads 1000",
        "certify " + shell_arg(dir / "a.h5") + " --samples 2000 --threads 1000"}) {
    // 8 MiB stacks (whatever the caller's limit): 1000 of them cannot fit
    const std::string line = "ulimit -s 8192; ulimit -v 409600; '" + std::string(HJC_EXE) + "' " + cmd +
                             " >/dev/null 2>" + shell_arg(dir / "err.txt");
    const int status = std::system(line.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << cmd;  // not a signal (std::terminate aborts)
    EXPECT_EQ(WEXITSTATUS(status), 1) << cmd;
    const std::string err = slurp(dir / "err.txt");
    EXPECT_NE(err.find("error: could not start thread "), std::string::npos) << err;
    EXPECT_NE(err.find(" of 1000 ("), std::string::npos) << err;
    EXPECT_NE(err.find("ask for fewer threads (--threads)"), std::string::npos) << err;
  }
  EXPECT_FALSE(fs::exists(dir / "b.h5"));
  EXPECT_FALSE(fs::exists(dir / "t.csv"));
#endif
}
