// `hjc plot` end to end: small specs compiled into a scratch directory,
// pictures decoded by tests/plot/probe.py (standard-library Python): the
// formats and their sizes, the V = 0 contour at the pixels where V changes
// sign analytically (1-D, 2-D, a 1-D slice of a 2-D file), traces, and every
// bad argument as one verbatim line, its exit code, and no file left behind.
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// here, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "../e2e/run.hpp"

#include "boat.hpp"

#include <gtest/gtest.h>

using namespace hjc::test;

namespace {

using hjc::test::kBoat;  // tests/plot/boat.hpp

// 1-D: net speed 0.5 for 1 s towards |x| < 1: V = 1.5 - |x| for |x| >= 0.5.
const char* const kOne = R"(system s {
  state { x in [-4, 4] nodes 161 }
  control     u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = u + d }
}
pred goal = 1 - abs(x)
spec reach = F[0,1] goal
)";

const char* const kCube = R"(system cube {
  state {
    x in [-2, 2] nodes 21
    y in [-2, 2] nodes 21
    z in [-2, 2] nodes 21
  }
  control u[3] in ball(center = 0, radius = 1)
  dynamics {
    x' = u[0]
    y' = u[1]
    z' = u[2]
  }
}
pred core = 0.5 - norm(x, y, z)
spec hit = F[0,0.5] core
)";

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

/// Writes `text` as NAME.stl in `dir` and compiles spec `spec` into NAME.h5 (extra: more options).
fs::path compile(const fs::path& dir, const std::string& name, const char* text, const std::string& spec = "",
                 const std::string& extra = "") {
  const fs::path stl = dir / (name + ".stl"), h5 = dir / (name + ".h5");
  std::ofstream(stl) << text;
  auto r = run_hjc("compile " + q(stl) + (spec.empty() ? "" : " --spec " + spec) + " -o " + q(h5) +
                       " --threads 2 --quiet " + extra,
                   dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  return h5;
}

/// Runs tests/plot/probe.py with these arguments; returns its exit code (a
/// failure, with its output, unless `expect_ok` is false).
int probe(const std::string& args, bool expect_ok = true) {
  const std::string cmd = python3() + " '" + HJC_SOURCE_DIR + "/tests/plot/probe.py' " + args + " 2>&1";
  std::string text;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) text += buf;
    int status = ::pclose(p);
    if (!WIFEXITED(status)) return -1;
    if (expect_ok && WEXITSTATUS(status) != 0) ADD_FAILURE() << "probe.py " << args << ":\n" << text;
    return WEXITSTATUS(status);
  }
  return -1;
}

/// Files in `dir` whose name starts with "fig" or ".fig" (an output or a temporary).
std::vector<std::string> figures_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto n = e.path().filename().string();
    if (n.rfind("fig", 0) == 0 || n.rfind(".fig", 0) == 0) out.push_back(n);
  }
  return out;
}

struct Cli : ::testing::Test {
  fs::path dir;
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = scratch_dir(std::string("plot_") + info->test_suite_name() + "_" + info->name());
  }
  /// `hjc plot ARGS` must fail with exit code `rc` and exactly `message` (one line) on stderr,
  /// leaving no picture or temporary file.
  void expect_error(const std::string& args, int rc, const std::string& message) {
    auto r = run_hjc("plot " + args, dir);
    EXPECT_EQ(r.rc, rc) << r.err;
    EXPECT_EQ(r.err, "hjc plot: error: " + message + "\n");
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(figures_in(dir), std::vector<std::string>{}) << args;
  }
};

TEST_F(Cli, EachFormatDecodesAtTheRequestedSize) {
  const auto h5 = compile(dir, "boat", kBoat, "dock");
  for (const std::string ext : {"png", "svg", "pdf"}) {
    const fs::path out = dir / ("fig." + ext);
    auto r = run_hjc("plot " + q(h5) + " --size 640x480 -o " + q(out), dir);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.out, "wrote " + out.string() + " (640x480, t = 0)\n");
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(probe(ext + "-size " + q(out) + " 640 480"), 0);
    fs::remove(out);
    EXPECT_EQ(figures_in(dir), std::vector<std::string>{}) << "a temporary file is left";
  }
  // the default size
  auto r = run_hjc("plot " + q(h5) + " -o " + q(dir / "fig.PNG"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(probe("png-size " + q(dir / "fig.PNG") + " 800 640"), 0);
}

TEST_F(Cli, TwoDZeroContourIsWhereVChangesSign) {
  const auto h5 = compile(dir, "boat", kBoat, "dock");
  const fs::path png = dir / "fig.png";
  auto r = run_hjc("plot " + q(h5) + " -o " + q(png), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  // V = 0 on |(x, y) - (1, 0)| = 1.5: at y = 0.3, x = 1 -+ sqrt(2.25 - 0.09); at x = 1.2, y = -+ sqrt(2.25 - 0.04)
  EXPECT_EQ(probe("zero-row " + q(png) + " -4 4 -4 4 0.3 -0.469694 2.469694"), 0);
  EXPECT_EQ(probe("zero-col " + q(png) + " -4 4 -4 4 1.2 -1.486607 1.486607"), 0);
  // a row through no zero of V: nothing of the contour's colour
  EXPECT_EQ(probe("zero-row " + q(png) + " -4 4 -4 4 2.5"), 0);
  // the predicates' zero sets in their colours: arena (the first, green) on |(x, y)| = 3.5,
  // goal (orange) on |(x, y) - (1, 0)| = 0.5, and not elsewhere
  EXPECT_EQ(probe("colour-near " + q(png) + " -4 4 -4 4 0 3.5 0 150 60 3"), 0);
  EXPECT_EQ(probe("colour-near " + q(png) + " -4 4 -4 4 -3.5 0 0 150 60 3"), 0);
  EXPECT_EQ(probe("colour-near " + q(png) + " -4 4 -4 4 1.5 0 235 130 0 3"), 0);
  EXPECT_EQ(probe("colour-near " + q(png) + " -4 4 -4 4 1 -0.5 235 130 0 3"), 0);
  EXPECT_EQ(probe("colour-near " + q(png) + " -4 4 -4 4 2 2 235 130 0 12", false), 1);
  EXPECT_EQ(probe("colour-near " + q(png) + " -4 4 -4 4 2 2 0 150 60 12", false), 1);
}

TEST_F(Cli, OneDZeroMarkersAreWhereVChangesSign) {
  const auto h5 = compile(dir, "one", kOne);
  const fs::path png = dir / "fig.png";
  auto r = run_hjc("plot " + q(h5) + " -o " + q(png), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(probe("zero-row " + q(png) + " -4 4 0 0 @0.3 -1.5 1.5"), 0);
  EXPECT_EQ(probe("zero-row " + q(png) + " -4 4 0 0 @0.8 -1.5 1.5"), 0);
}

TEST_F(Cli, ASliceOfATwoDFileIsInterpolatedAtTheSliceCoordinate) {
  const auto h5 = compile(dir, "boat", kBoat, "dock");
  const fs::path png = dir / "fig.png";
  // y = 0.3 is between nodes (spacing 0.2): V along it changes sign at x = 1 -+ sqrt(2.25 - 0.09)
  auto r = run_hjc("plot " + q(h5) + " --slice y=0.3 -o " + q(png), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(probe("zero-row " + q(png) + " -4 4 0 0 @0.5 -0.469694 2.469694"), 0);
}

TEST_F(Cli, ThreeDNeedsASliceAndDrawsTheFreeAxes) {
  const auto h5 = compile(dir, "cube", kCube);
  expect_error(q(h5) + " -o " + q(dir / "fig.png"), 1,
               h5.string() + " is 3-D (x, y, z): x, y, z free; fix all but two with --slice, e.g. --slice z=0");
  expect_error(q(h5) + " --slice z=0,y=0 -o " + q(dir / "fig.png") + " --overlay " + q(dir / "none.h5"), 1,
               "--overlay: " + (dir / "none.h5").string() + ": no such file");
  auto r = run_hjc("plot " + q(h5) + " --slice z=0.1 -o " + q(dir / "fig.png"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  // V = 1 - |(x, y, z)| (reach the ball of radius 0.5 at speed 1 for 0.5 s): on the slice z = 0.1
  // (between nodes), V = 0 at x = -+ sqrt(1 - 0.01 - 0.09) on y = 0.3, and at y = the same on x = 0.3
  EXPECT_EQ(probe("zero-row " + q(dir / "fig.png") + " -2 2 -2 2 0.3 -0.948683 0.948683"), 0);
  EXPECT_EQ(probe("zero-col " + q(dir / "fig.png") + " -2 2 -2 2 0.3 -0.948683 0.948683"), 0);
}

TEST_F(Cli, TracesAreDrawnWithTheirStart) {
  const auto h5 = compile(dir, "boat", kBoat, "dock");
  const fs::path csv = dir / "run.csv";
  std::ofstream(csv) << "t,x,y,u[0],u[1],d[0],d[1],V,stage\n0,-3,-3,0,0,0,0,-1,0\n1,-2,-1,0,0,0,0,-1,0\n"
                        "2,0,0,0,0,0,0,0.5,0\n";
  const fs::path png = dir / "fig.png";
  auto r = run_hjc("plot " + q(h5) + " --trace " + q(csv) + " -o " + q(png), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(probe("colour-near " + q(png) + " -4 4 -4 4 -3 -3 110 40 170"), 0);  // the start disc
  EXPECT_EQ(probe("colour-near " + q(png) + " -4 4 -4 4 -1 -0.5 110 40 170"), 0);  // along the line
  EXPECT_EQ(probe("colour-near " + q(png) + " -4 4 -4 4 3 3 110 40 170", false), 1) << "trace colour where no trace is";
}

TEST_F(Cli, OverlayDrawsTheOtherFilesZeroDashed) {
  const auto h5 = compile(dir, "boat", kBoat, "dock");
  const auto other = compile(dir, "quick", kBoat, "quick");  // V = 0 on the circle of radius 1
  const fs::path png = dir / "fig.png";
  auto r = run_hjc("plot " + q(h5) + " --overlay " + q(other) + " -o " + q(png), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(probe("colour-near " + q(png) + " -4 4 -4 4 1 1 90 90 90 12"), 0);
  EXPECT_EQ(probe("colour-near " + q(png) + " -4 4 -4 4 1 -1 90 90 90 12"), 0);
}

TEST_F(Cli, BadArgumentsAreOneLineAndLeaveNoFile) {
  const auto h5 = compile(dir, "boat", kBoat, "dock", "--every 1.5");  // snapshots at 0, 1.5, 2 (the horizon)
  const std::string stored_times = "0, 1.5, 2";
  const auto one = compile(dir, "one", kOne);
  const std::string f = q(h5), png = q(dir / "fig.png");
  const std::string hs = h5.string();

  expect_error(f + " -o " + q(dir / "fig.jpg"), 2,
               "-o " + (dir / "fig.jpg").string() + ": unknown format '.jpg'; the formats are .png, .svg and .pdf");
  expect_error(f + " -o " + q(dir / "fig"), 2,
               "-o " + (dir / "fig").string() + ": unknown format (no extension); the formats are .png, .svg and .pdf");
  expect_error(f + " --slice z=1 -o " + png, 1, "--slice z=1: " + hs + " has no state 'z'; the states are x, y");
  expect_error(f + " --slice y=9 -o " + png, 1, "--slice y=9: outside the axis y in [-4, 4]");
  expect_error(f + " --slice x=0,y=0 -o " + png, 1, "--slice fixes every state of " + hs + " (x, y); leave one or two free");
  expect_error(f + " --slice y -o " + png, 2, "--slice: expected name=value, got 'y'");
  expect_error(f + " --slice y=abc -o " + png, 2, "--slice y: 'abc' is not a finite number");
  expect_error(f + " --slice y=1,y=2 -o " + png, 2, "--slice: y is given twice");
  expect_error(f + " --size 12 -o " + png, 2, "--size 12: expected WIDTHxHEIGHT in pixels, each 100 to 8000 (e.g. 800x640)");
  expect_error(f + " --time 9 -o " + png, 1, "--time 9: " + hs + " stores no value at t = 9; the stored times are " + stored_times);

  const fs::path csv = dir / "run.csv";
  std::ofstream(csv) << "t,x,V\n0,1,0.5\n";
  expect_error(f + " --trace " + q(csv) + " -o " + png, 1,
               "--trace " + csv.string() + ": no column for the state 'y' (the columns are t, x, V)");
  expect_error(f + " --trace " + q(dir / "none.csv") + " -o " + png, 1,
               "--trace: " + (dir / "none.csv").string() + ": cannot read the trace: no such file");

  expect_error(q(dir / "none.h5") + " -o " + png, 1, (dir / "none.h5").string() + ": no such file");
  expect_error(q(csv) + " -o " + png, 1, csv.string() + ": not an HDF5 file");
  expect_error(f + " -o " + q(dir / "no" / "such" / "fig.png"), 1,
               "-o " + (dir / "no" / "such" / "fig.png").string() + ": cannot write in " +
                   (dir / "no" / "such").string() + ": No such file or directory");
  expect_error(f + " --overlay " + q(one) + " -o " + png, 1,
               "--overlay " + one.string() + ": its states are (x), not (x, y) as in " + hs);
  expect_error(f + " --overlay " + q(dir / "none.h5") + " -o " + png, 1,
               "--overlay: " + (dir / "none.h5").string() + ": no such file");

  // a usage error CLI11 reports: no -o
  auto r = run_hjc("plot " + f, dir);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--output is required"), std::string::npos) << r.err;
}

TEST_F(Cli, AFailedPlotKeepsAnOlderPictureOfTheSameName) {
  const auto h5 = compile(dir, "boat", kBoat, "dock");
  const fs::path png = dir / "fig.png";
  ASSERT_EQ(run_hjc("plot " + q(h5) + " -o " + q(png), dir).rc, 0);
  const auto before = slurp(png);
  auto r = run_hjc("plot " + q(h5) + " --slice y=9 -o " + q(png), dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(slurp(png), before);
  EXPECT_EQ(figures_in(dir), std::vector<std::string>{"fig.png"});
}

}  // namespace
