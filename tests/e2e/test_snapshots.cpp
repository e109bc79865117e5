// The value file's time history and size: the snapshot rules (`output ...
// every`, the default every H/40, `at` lists), the steps landing on every
// snapshot time, the chunked and compressed value arrays in both
// precisions, `hjc eval` on many points, and a write that fails for lack of
// space (exit 1, a message, no file, no crash in HDF5's shutdown).
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// here, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "run.hpp"

#include "compiler/lower/lower.hpp"
#include "hjc/hjc.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace hjc::test;

namespace {

hjc::Model model_of(const std::string& text) { return hjc::build_model(hjc::parse_string(text).take()); }

/// A 1-D reach-avoid on [0, 2] with a `solve` block `block` (may be empty).
std::string line_spec(const std::string& block) {
  return "system line {\n  state { x in [-2, 2] nodes 81 }\n  control u in [-1, 1]\n"
         "  disturbance d in [-0.25, 0.25]\n  dynamics { x' = u + d }\n}\n"
         "pred goal = 0.3 - abs(x - 1)\npred safe = 1.8 - abs(x)\nspec s = safe U[0,2] goal\n" +
         block;
}

std::vector<double> times_of(const hjc::rt::ValueStage& st) {
  std::vector<double> ts;
  for (const auto& sn : st.snapshots) ts.push_back(sn.time);
  return ts;
}

}  // namespace

TEST(SnapshotTimes, EveryGivesTheMultiplesInTheSliceAndBothEnds) {
  using hjc::snapshot_times;
  EXPECT_EQ(snapshot_times(0.3, 1.0, false, {}, 0.25), (std::vector<double>{0.3, 0.5, 0.75, 1.0}));
  // 3 * 0.1 is 0.30000000000000004 in doubles: stored as 0.3, as written
  auto ts = snapshot_times(0.0, 0.5, false, {}, 0.1);
  ASSERT_EQ(ts.size(), 6u);
  EXPECT_EQ(ts[3], 0.3);
  EXPECT_EQ(ts.back(), 0.5);
  // a multiple within rounding of an end is that end (no step of 1e-16)
  ts = snapshot_times(0.0, 0.3, false, {}, 0.1);
  EXPECT_EQ(ts, (std::vector<double>{0.0, 0.1, 0.2, 0.3}));
  // a step longer than the slice: its two ends
  EXPECT_EQ(snapshot_times(2.0, 2.5, false, {}, 10.0), (std::vector<double>{2.0, 2.5}));
  // a stage solved once: relative times, every applies, a list does not
  EXPECT_EQ(snapshot_times(0.0, 1.0, true, {0.5, 3.0}, std::nullopt), std::vector<double>{});
  EXPECT_EQ(snapshot_times(0.0, 1.0, true, {0.7}, 0.5), (std::vector<double>{0.0, 0.5, 1.0}));
  // a list alone: just the listed times inside the slice
  EXPECT_EQ(snapshot_times(1.0, 2.0, false, {0.0, 1.5, 2.0, 5.0}, std::nullopt), (std::vector<double>{1.5, 2.0}));
  // both: the union
  EXPECT_EQ(snapshot_times(0.0, 1.0, false, {0.3}, 0.5), (std::vector<double>{0.0, 0.3, 0.5, 1.0}));
  EXPECT_EQ(snapshot_times(0.0, 1.0, false, {0.5 + 1e-12, 1.0 - 1e-12}, 0.5), (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_THROW(snapshot_times(0.0, 1.0, false, {}, 0.0), std::invalid_argument);
  EXPECT_THROW(snapshot_times(0.0, 10.0, false, {}, 1e-9), std::invalid_argument);  // 10^10 snapshots
}

TEST(SnapshotRule, DefaultIsEveryHorizonOver40AndAListOrEveryReplacesIt) {
  auto m = model_of(line_spec(""));
  auto r = hjc::resolve_settings(m, "s", {});
  ASSERT_TRUE(r.output_every.has_value());
  EXPECT_DOUBLE_EQ(*r.output_every, 2.0 / hjc::default_snapshots_per_horizon);
  EXPECT_TRUE(r.output_times.empty());
  EXPECT_NE(r.output_rule.find("default"), std::string::npos) << r.output_rule;

  m = model_of(line_spec("solve { output \"s.h5\" at 0, 1 }\n"));
  r = hjc::resolve_settings(m, "s", {});
  EXPECT_FALSE(r.output_every.has_value());
  EXPECT_EQ(r.output_times, (std::vector<double>{0.0, 1.0}));

  m = model_of(line_spec("solve { output \"s.h5\" every 0.5; store single }\n"));
  r = hjc::resolve_settings(m, "s", {});
  EXPECT_EQ(r.output_every, 0.5);
  EXPECT_TRUE(r.output_times.empty());
  EXPECT_TRUE(r.single_precision);
  // a later clause replaces the rule of an earlier one
  m = model_of(line_spec("solve { output \"s.h5\" every 0.5\n output \"s.h5\" at 1 }\n"));
  r = hjc::resolve_settings(m, "s", {});
  EXPECT_FALSE(r.output_every.has_value());
  EXPECT_EQ(r.output_times, std::vector<double>{1.0});

  // the options replace the spec's rule (SolveOptions::output_every is --every)
  r = hjc::resolve_settings(m, "s", hjc::SolveOptions{.output_every = 0.25, .single_precision = false});
  EXPECT_EQ(r.output_every, 0.25);
  EXPECT_TRUE(r.output_times.empty());
  EXPECT_FALSE(r.single_precision);
  EXPECT_THROW(hjc::resolve_settings(m, "s", hjc::SolveOptions{.output_every = -1.0}), std::invalid_argument);
  EXPECT_THROW(hjc::resolve_settings(m, "s", hjc::SolveOptions{.output_every = NAN}), std::invalid_argument);
}

// Every stage keeps the multiples of the step in its slice and both ends:
// nested stages solved once (relative times) and lockstep groups included;
// a snapshot exists only where a time step landed exactly.
TEST(SnapshotRule, EveryStageOfAPlanHoldsItsSlice) {
  auto model = hjc::build_model(hjc::parse_file(std::string(HJC_SOURCE_DIR) + "/tests/compiler/specs/rules.stl").take());
  auto plan = hjc::plan(model, "raa_late_nested");
  bool solved_once = false, lockstep = false;
  for (const auto& st : plan.stages) {
    solved_once = solved_once || st.solve_once;
    lockstep = lockstep || st.group.has_value();
  }
  ASSERT_TRUE(solved_once && lockstep) << "the spec no longer has both kinds of stage";
  auto sol = hjc::solve(model, plan, hjc::SolveOptions{.threads = 2, .nodes = 41, .output_every = 0.25});
  const auto& vf = sol.data();
  ASSERT_EQ(vf.stages.size(), plan.stages.size());
  for (std::size_t k = 0; k < plan.stages.size(); ++k) {
    SCOPED_TRACE("stage " + std::to_string(k + 1));
    const auto& st = plan.stages[k];
    EXPECT_EQ(times_of(vf.stages[k]), hjc::snapshot_times(st.t0, st.t1, st.solve_once, {}, 0.25));
    EXPECT_EQ(times_of(vf.stages[k]).front(), st.t0);
    EXPECT_EQ(times_of(vf.stages[k]).back(), st.t1);
    // both ends, and at least every multiple of 0.25 strictly between them
    const auto inner = static_cast<std::size_t>(std::max(0.0, std::ceil((st.t1 - st.t0) / 0.25) - 1));
    EXPECT_GE(vf.stages[k].snapshots.size(), 2u + inner);
    for (const auto& sn : vf.stages[k].snapshots) EXPECT_EQ(sn.values.size(), 41u);
  }
  EXPECT_EQ(vf.output_every, 0.25);
  // the answer at a stored time of its chain
  EXPECT_NO_THROW((void)sol.value({0.0}, 0.25));
}

// An `at` list works as written: those times (and each stage's t0), no more.
TEST(SnapshotRule, AnAtListIsJustThoseTimes) {
  auto dir = scratch_dir("snapshots_at");
  std::ofstream(dir / "s.stl") << line_spec("solve { output \"s.h5\" at 0, 1.5 }\n");
  auto r = run_hjc("compile '" + (dir / "s.stl").string() + "' --threads 2 -q", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  auto vf = hjc::rt::read_value_file((dir / "s.h5").string());
  ASSERT_EQ(vf.stages.size(), 1u);
  EXPECT_EQ(times_of(vf.stages[0]), (std::vector<double>{0.0, 1.5}));
  EXPECT_EQ(vf.output_times, (std::vector<double>{0.0, 1.5}));
  EXPECT_EQ(vf.output_every, 0.0);

  // nothing said: the default, every 2/40 = 0.05 (41 snapshots); --every replaces the list
  std::ofstream(dir / "d.stl") << line_spec("");
  r = run_hjc("compile '" + (dir / "d.stl").string() + "' --threads 2", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("file: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("42 value arrays (snapshots every 0.05 (the default: horizon 2 / 40))"), std::string::npos)
      << r.err;
  vf = hjc::rt::read_value_file((dir / "d.h5").string());
  EXPECT_EQ(vf.stages[0].snapshots.size(), 41u);
  r = run_hjc("compile '" + (dir / "s.stl").string() + "' --threads 2 -q --every 0.5 -o '" + (dir / "e.h5").string() + "'",
              dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  vf = hjc::rt::read_value_file((dir / "e.h5").string());
  EXPECT_EQ(times_of(vf.stages[0]), (std::vector<double>{0.0, 0.5, 1.0, 1.5, 2.0}));
  r = run_hjc("compile '" + (dir / "s.stl").string() + "' -q --every 0", dir);
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("--every"), std::string::npos) << r.err;
}

// Both precisions round-trip through the file; single holds float32
// (recorded in the file), and hjc eval and Solution::load read it as double.
TEST(StorePrecision, BothPrecisionsRoundTrip) {
  auto dir = scratch_dir("precision");
  auto model = model_of(line_spec(""));
  auto plan = hjc::plan(model, "s");
  auto sol = hjc::solve(model, plan, hjc::SolveOptions{.threads = 2, .output_every = 0.5});
  const auto d = (dir / "d.h5").string(), s = (dir / "s.h5").string();
  sol.save(d);
  sol.data().single_precision = true;
  sol.save(s);
  auto back_d = hjc::Solution::load(d), back_s = hjc::Solution::load(s);
  EXPECT_FALSE(back_d.data().single_precision);
  EXPECT_TRUE(back_s.data().single_precision);
  EXPECT_EQ(back_d.data().answer.values, sol.data().answer.values);
  ASSERT_EQ(back_s.data().stages.size(), sol.data().stages.size());
  for (std::size_t k = 0; k < sol.data().stages.size(); ++k) {
    const auto& a = sol.data().stages[k].snapshots;
    const auto& bd = back_d.data().stages[k].snapshots;
    const auto& bs = back_s.data().stages[k].snapshots;
    ASSERT_EQ(bs.size(), a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(bd[i].values, a[i].values);
      for (std::size_t j = 0; j < a[i].values.size(); ++j)
        ASSERT_EQ(bs[i].values[j], static_cast<double>(static_cast<float>(a[i].values[j])));
    }
  }
  EXPECT_LT(std::filesystem::file_size(s), std::filesystem::file_size(d));
  auto j = eval_json(s, "x=1", dir, "--time 0.5");
  EXPECT_NEAR(j["value"].get<double>(), sol.value({1.0}, 0.5), 1e-6);
  EXPECT_NE(j["value"].get<double>(), 0.0);
  // the layout as h5py sees it: float32, chunked one snapshot a chunk, shuffle + gzip
  const std::string py = python3() + " -c \"import h5py, sys\n"
                         "f = h5py.File(sys.argv[1])\n"
                         "v = f['stages/0/values']\n"
                         "assert v.dtype == 'float32' and f['value'].dtype == 'float32', v.dtype\n"
                         "assert v.chunks == (1, 81) and v.compression == 'gzip' and v.shuffle, (v.chunks, v.compression)\n"
                         "assert f.attrs['store_precision'] in (b'single', 'single')\n"
                         "assert float(f.attrs['output_every']) == 0.5\n"
                         "assert list(f['stages/0/times'][()]) == [0.0, 0.5, 1.0, 1.5, 2.0]\n"
                         "\" '" + s + "' >'" + (dir / "py.txt").string() + "' 2>&1";
  EXPECT_EQ(std::system(py.c_str()), 0) << slurp(dir / "py.txt");
}

// The acceptance figure on a smaller Air3D grid: with `every 0.1` over its
// 2.8 s, single precision stores the value arrays in at most a third of
// their float64 size; double precision still saves a quarter.
TEST(StorePrecision, CompressedFileSizes) {
  auto dir = scratch_dir("ratio");
  const std::string spec = "'" + spec_path("air3d.stl") + "'";
  const std::size_t nodes = 31 * 24 * 30, arrays = 1 + 29;  // V(., 0), then 0, 0.1, ..., 2.8
  const double raw = static_cast<double>(nodes * arrays * sizeof(double));
  for (const std::string precision : {"single", "double"}) {
    const auto out = dir / (precision + ".h5");
    auto r = run_hjc("compile " + spec + " --nodes x=31,y=24,psi=30 --every 0.1 --threads 2 --store-precision " +
                         precision + " -o '" + out.string() + "'",
                     dir);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.err.find(std::to_string(arrays) + " value arrays"), std::string::npos) << r.err;
    const double ratio = static_cast<double>(std::filesystem::file_size(out)) / raw;
    EXPECT_LE(ratio, precision == "single" ? 1.0 / 3.0 : 0.75) << precision;
    EXPECT_GT(ratio, 0.05) << precision;  // not empty
  }
}

// `hjc eval` on many points: repeated --at, and --points FILE.csv with an
// optional t column; one row (one JSON object) per point.
TEST(CliEvalMany, RepeatedAtAndAPointsFile) {
  auto dir = scratch_dir("eval_many");
  std::ofstream(dir / "s.stl") << line_spec("solve { output \"s.h5\" every 0.5 }\n");
  auto r = run_hjc("compile '" + (dir / "s.stl").string() + "' --threads 2 -q", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string f = "'" + (dir / "s.h5").string() + "'";
  auto sol = hjc::Solution::load((dir / "s.h5").string());

  r = run_hjc("eval " + f + " --at x=1 --at x=-1.5 --at x=0.25 --json", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 3u);
  EXPECT_DOUBLE_EQ(j[0]["value"].get<double>(), sol.value({1.0}));
  EXPECT_DOUBLE_EQ(j[1]["value"].get<double>(), sol.value({-1.5}));
  EXPECT_DOUBLE_EQ(j[2]["point"]["x"].get<double>(), 0.25);

  std::ofstream(dir / "p.csv") << "# points\nx, t\n1, 0\n\n0.5,1.5\n-1,0.5\n";
  r = run_hjc("eval " + f + " --points '" + (dir / "p.csv").string() + "' --json", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 3u);
  EXPECT_DOUBLE_EQ(j[1]["time"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j[1]["value"].get<double>(), sol.value({0.5}, 1.5));
  EXPECT_DOUBLE_EQ(j[2]["value"].get<double>(), sol.value({-1.0}, 0.5));
  // text: a header and one row a point
  r = run_hjc("eval " + f + " --points '" + (dir / "p.csv").string() + "' --at x=0", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  std::istringstream rows(r.out);
  std::vector<std::string> lines;
  for (std::string line; std::getline(rows, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u) << r.out;
  EXPECT_EQ(lines[0].rfind("x ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("verdict"), std::string::npos) << lines[0];
  EXPECT_EQ(lines[1].rfind("0 ", 0), 0u) << lines[1];  // the --at point first, then the file's rows
  EXPECT_NE(lines[3].find("1.5"), std::string::npos) << lines[3];
  // one --at keeps the paragraph form
  r = run_hjc("eval " + f + " --at x=1", dir);
  EXPECT_NE(r.out.find("V = "), std::string::npos) << r.out;
}

TEST(CliEvalMany, BadInputIsAOneLineErrorNamingTheLine) {
  auto dir = scratch_dir("eval_many_errors");
  std::ofstream(dir / "s.stl") << line_spec("solve { output \"s.h5\" at 0 }\n");
  auto r = run_hjc("compile '" + (dir / "s.stl").string() + "' --threads 2 -q", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string f = "'" + (dir / "s.h5").string() + "'";
  struct Case {
    std::string csv, message;
  };
  const std::vector<Case> cases = {
      {"x\n1\nabc\n", "p.csv:3: column x: 'abc' is not a finite number"},
      {"x,t\n1\n", "p.csv:2: a row of 1 value, but the header has 2 columns"},
      {"y\n1\n", "p.csv:1: unknown column 'y'; the states are x (and an optional t)"},
      {"t\n1\n", "p.csv:1: no column for state 'x'"},
      {"x\n7\n", "p.csv:2: x = 7 is outside the grid"},
      {"x,t\n0,0.7\n", "p.csv:2: stage 1 (t in [0, 2]) stores V only at t = 0, which does not cover t = 0.7"},
      {"x\n", "p.csv: no points after the header"},
  };
  for (const auto& c : cases) {
    std::ofstream(dir / "p.csv") << c.csv;
    r = run_hjc("eval " + f + " --points '" + (dir / "p.csv").string() + "'", dir);
    EXPECT_EQ(r.rc, 1) << c.csv;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.csv << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  r = run_hjc("eval " + f + " --points '" + (dir / "none.csv").string() + "'", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("none.csv: cannot read the points file"), std::string::npos) << r.err;
  r = run_hjc("eval " + f + " --at x=0 --at x=9", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--at x=9: x = 9 is outside the grid"), std::string::npos) << r.err;
  r = run_hjc("eval " + f + " --at x=0,x=1", dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("x is given twice"), std::string::npos) << r.err;
  r = run_hjc("eval " + f, dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--points"), std::string::npos) << r.err;
}

// A disk that fills during the write: the file-size limit (ulimit -f, with
// SIGXFSZ ignored, so write() fails as on a full disk: EFBIG instead of
// ENOSPC) stands in for a full file system, without mount. Before the fix
// HDF5 was left an open file it could not flush, and its shutdown at exit
// crashed (rc 139) after the message.
// Under a file size limit between the file's size and its uncompressed
// bound (Air3D: 20.9 MiB written, 32.7 MiB of arrays), the file is written
// as without the limit: the disk reservation stops at the limit and the
// writes count their compressed chunks against it. Below the file's size
// it is the clear error, with no file left.
TEST(CliCompile, AFileThatFitsUnderTheFileSizeLimitIsWritten) {
  auto dir = scratch_dir("size_limit");
  auto compile = [&](const std::string& limit_kib, const fs::path& out) {
    const std::string cmd = "bash -c \"ulimit -f " + limit_kib + "; exec '" + std::string(HJC_EXE) + "' compile '" +
                            spec_path("air3d.stl") + "' --threads 2 -q -o '" + out.string() + "'\" 2>'" +
                            (dir / "err.txt").string() + "'";
    const int status = std::system(cmd.c_str());
    return std::make_pair(status, slurp(dir / "err.txt"));
  };
  const auto free_out = dir / "free.h5", fits = dir / "fits.h5", over = dir / "over.h5";
  ASSERT_EQ(compile("unlimited", free_out).first, 0);
  ASSERT_GT(fs::file_size(free_out), 20u << 20);
  auto [status, err] = compile("25000", fits);  // KiB: 24.4 MiB
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal: " << err;
  ASSERT_EQ(WEXITSTATUS(status), 0) << err;
  const auto a = hjc::rt::read_value_file(free_out.string()), b = hjc::rt::read_value_file(fits.string());
  EXPECT_EQ(a.answer.values, b.answer.values);
  ASSERT_EQ(a.stages.size(), b.stages.size());
  for (std::size_t i = 0; i < a.stages.size(); ++i) {
    ASSERT_EQ(a.stages[i].snapshots.size(), b.stages[i].snapshots.size());
    for (std::size_t k = 0; k < a.stages[i].snapshots.size(); ++k)
      EXPECT_EQ(a.stages[i].snapshots[k].values, b.stages[i].snapshots[k].values) << i << " " << k;
  }
  std::tie(status, err) = compile("15000", over);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal: " << err;
  EXPECT_EQ(WEXITSTATUS(status), 1) << err;
  EXPECT_NE(err.find("File too large: it needs more than the file size limit (ulimit -f) of 15360000 bytes"),
            std::string::npos) << err;
  EXPECT_FALSE(fs::exists(over));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(CliCompile, AFullDiskIsAnErrorWithNoFileAndNoCrash) {
  auto dir = scratch_dir("full_disk");
  const auto out = dir / "d.h5";
  const std::string cmd = "sh -c \"trap '' XFSZ; ulimit -f 64; exec '" + std::string(HJC_EXE) + "' compile '" +
                          spec_path("drone.stl") + "' --threads 2 -q -o '" + out.string() + "'\" >'" +
                          (dir / "out.txt").string() + "' 2>'" + (dir / "err.txt").string() + "'";
  const int status = std::system(cmd.c_str());
  const std::string err = slurp(dir / "err.txt");
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal: " << err;
  EXPECT_EQ(WEXITSTATUS(status), 1) << err;
  EXPECT_NE(err.find("hjc compile: error: " + out.string() + ": cannot write the file"), std::string::npos) << err;
  EXPECT_NE(err.find("File too large"), std::string::npos) << err;
  EXPECT_NE(err.find("was not written"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}
