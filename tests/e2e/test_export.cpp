// `hjc export OUT.h5 --controller -o table.csv|table.h5`: on 1-D reach tasks
// whose optimal control is known (x' = u + d, u in [-1, 1]: u* = +1 left of
// the target, -1 right of it, d* the opposite end of D) the table holds it
// at the nodes away from the switching point; the CSV and the HDF5 table
// hold the same numbers; every row is what the in-process controller
// (hjc::PlanController) computes at that node and time, and what
// Solution::control says for the stage acting then, the argmax of the
// stored V's central differences recomputed from the value file alone (with
// negative controls), and what `hjc simulate` applies at a node; the .h5 is
// checksummed as a value file is; under a file size limit a table that fits
// is written and one that does not is a clear error; plans whose acting
// stage depends on the path are refused (one stage alone is exported on
// request); bad arguments are one-line errors that leave no file; a signal
// leaves no temporary file.
// GCC 12 warns (-Wrestrict) about its own inlined std::string concatenation
// here, a known false positive (GCC PR 105651).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "run.hpp"

#include "hjc/hjc.hpp"

#include <fmt/format.h>

#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cmath>
#include <csignal>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace hjc::test;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// x' = u + d toward the target |x - 2| < 0.5 within 3: the net speed toward
// it is 0.5, so V(x, t) = 0.5 - (|x - 2| - 0.5 (3 - t)) where that is below
// 0.5, with slope -sign(x - 2): u* = sign(2 - x), d* = -0.5 sign(2 - x).
constexpr const char* kReach = R"(system line {
  state { x in [-4, 4] nodes 81 }
  control     u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = u + d }
}
pred goal = 0.5 - abs(x - 2)
spec reach = F[0,3] goal
)";

// The same task at a speed that drops at t = 1.5: Algorithm 1 splits it
// into two slices, stage 2 on [0, 1.5] then stage 1 on [1.5, 3].
constexpr const char* kSlices = R"(system conveyor {
  param speed(t) = piecewise { 1 on [0,1.5); 0.5 on [1.5,3] }
  state { x in [-4, 4] nodes 81 }
  control     u in [-1, 1]
  disturbance d in [-0.25, 0.25]
  dynamics { x' = speed(t) * u + d }
}
pred goal = 0.5 - abs(x - 2)
spec reach = F[0,3] goal
)";

// Shapes whose acting stage depends on the path.
constexpr const char* kShapes = R"(system line {
  state { x in [-4, 4] nodes 81 }
  control     u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics { x' = u + d }
}
pred goal = 0.5 - abs(x - 2)
pred home = 0.5 - abs(x + 2)
pred safe = 3 - abs(x)
spec seq = F[0,3] (goal & F[0,2] home)
spec both = F[0,3] goal & G[0,3] safe
spec either = F[0,3] goal | G[0,3] safe
spec now = goal
spec visit = F[0,6] goal & F[0,6] home
)";

/// `text` compiled (spec `spec`, snapshots every 0.25) into dir/NAME.h5.
fs::path compiled(const fs::path& dir, const std::string& name, const std::string& text, const std::string& spec,
                  const std::string& extra = "") {
  const auto stl = dir / (name + ".stl"), out = dir / (name + ".h5");
  std::ofstream(stl) << text;
  auto r = run_hjc("compile " + q(stl) + " --spec " + spec + " --every 0.25 --threads 2 -q -o " + q(out) + " " + extra,
                   dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  return out;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

Csv read_csv(const fs::path& p) {
  Csv c;
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) c.header.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) row.push_back(std::strtod(cell.c_str(), nullptr));
    EXPECT_EQ(row.size(), c.header.size()) << line;
    c.rows.push_back(std::move(row));
  }
  return c;
}

/// Every file in `dir`, for "nothing was left".
std::set<std::string> files_in(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

/// A whole float64 dataset.
std::vector<double> read_doubles(hid_t f, const std::string& name) {
  const hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(ds, 0) << name;
  const hid_t space = H5Dget_space(ds);
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  EXPECT_GE(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << name;
  H5Sclose(space);
  H5Dclose(ds);
  return v;
}

std::vector<hsize_t> dims_of(hid_t f, const std::string& name) {
  const hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(ds);
  std::vector<hsize_t> d(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, d.data(), nullptr);
  H5Sclose(space);
  H5Dclose(ds);
  return d;
}

/// A string attribute, fixed-length (what hjc writes: in the checksummed
/// object header) or variable-length.
std::string string_attr(hid_t obj, const char* name) {
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  EXPECT_GE(a, 0) << name;
  const hid_t type = H5Aget_type(a);
  std::string s;
  if (H5Tis_variable_str(type) > 0) {
    char* p = nullptr;
    if (H5Aread(a, type, &p) >= 0 && p) {
      s = p;
      H5free_memory(p);
    }
  } else {
    std::vector<char> buf(H5Tget_size(type) + 1, '\0');
    if (H5Aread(a, type, buf.data()) >= 0) s = buf.data();
  }
  H5Tclose(type);
  H5Aclose(a);
  return s;
}

double number_attr(hid_t obj, const char* name) {
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  double v = std::nan("");
  H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  return v;
}

/// A string[n] dataset; `fixed` says whether its strings are fixed-length
/// (as hjc writes them: nothing in the unchecksummed global heap).
std::vector<std::string> string_dataset(hid_t f, const std::string& name, bool* fixed = nullptr) {
  const hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(ds);
  const hid_t type = H5Dget_type(ds);
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
  std::vector<std::string> out;
  const bool variable = H5Tis_variable_str(type) > 0;
  if (fixed) *fixed = !variable;
  if (variable) {
    std::vector<char*> p(n, nullptr);
    if (!p.empty() && H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) >= 0)
      for (char* c : p) {
        out.emplace_back(c ? c : "");
        H5free_memory(c);
      }
  } else {
    const std::size_t width = H5Tget_size(type);
    std::vector<char> buf(width * n + 1, '\0');
    if (n > 0 && H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) >= 0)
      for (std::size_t i = 0; i < n; ++i) out.emplace_back(buf.data() + i * width, strnlen(buf.data() + i * width, width));
  }
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(ds);
  return out;
}

/// Whether dataset `name` has HDF5's Fletcher-32 filter (every chunk checksummed).
bool has_fletcher32(hid_t f, const std::string& name) {
  const hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(ds, 0) << name;
  const hid_t dcpl = H5Dget_create_plist(ds);
  bool found = false;
  for (int i = 0, n = H5Pget_nfilters(dcpl); i < n; ++i) {
    unsigned flags = 0;
    size_t nelmts = 0;
    unsigned filter_config = 0;
    if (H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &nelmts, nullptr, 0, nullptr, &filter_config) ==
        H5Z_FILTER_FLETCHER32)
      found = true;
  }
  H5Pclose(dcpl);
  H5Dclose(ds);
  return found;
}

double sign(double v) { return v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0; }

}  // namespace

// u* = sign(2 - x), d* = -0.5 sign(2 - x) at every node away from the
// target's reach at that time, at each stored time, and the table's rows
// are the grid's nodes and the file's times.
TEST(Export, OneDimensionalReachHasTheKnownControl) {
  auto dir = scratch_dir("export_reach");
  const auto h5 = compiled(dir, "reach", kReach, "reach");
  auto r = run_hjc("export " + q(h5) + " --controller -o " + q(dir / "table.csv"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + (dir / "table.csv").string() + ": u* and d* of the whole plan: stage 1 on [0, 3]"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("81 nodes x 13 times = 1053 rows"), std::string::npos) << r.out;
  const Csv c = read_csv(dir / "table.csv");
  ASSERT_EQ(c.header, (std::vector<std::string>{"t", "stage", "x", "u", "d"}));
  ASSERT_EQ(c.rows.size(), 81u * 13u);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    const auto& row = c.rows[i];
    const double t = row[0], x = row[2], u = row[3], d = row[4];
    EXPECT_DOUBLE_EQ(t, 0.25 * static_cast<double>(i / 81)) << i;
    EXPECT_EQ(row[1], 1.0) << i;
    EXPECT_NEAR(x, -4.0 + 0.1 * static_cast<double>(i % 81), 1e-12) << i;
    EXPECT_LE(std::abs(u), 1.0) << i;
    EXPECT_LE(std::abs(d), 0.5) << i;
    if (std::abs(x - 2.0) <= 0.5 + 0.5 * (3.0 - t) + 0.2) continue;  // V is flat or kinked near here
    ++checked;
    EXPECT_EQ(u, sign(2.0 - x)) << "t = " << t << ", x = " << x;
    EXPECT_EQ(d, -0.5 * sign(2.0 - x)) << "t = " << t << ", x = " << x;
  }
  EXPECT_GT(checked, 500u);
}

// The .h5 table and the CSV hold the same numbers, with the grid, the
// components' names, each stage's times and when it acts, and how to
// interpolate.
TEST(Export, CsvAndHdf5Agree) {
  auto dir = scratch_dir("export_agree");
  const auto h5 = compiled(dir, "slices", kSlices, "reach");
  ASSERT_EQ(run_hjc("export " + q(h5) + " --controller -o " + q(dir / "t.csv"), dir).rc, 0);
  auto r = run_hjc("export " + q(h5) + " --controller -o " + q(dir / "t.h5") + " --json", dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["rows"].get<int>(), 81 * 14);
  EXPECT_EQ(j["stages"].size(), 2u);
  const Csv c = read_csv(dir / "t.csv");
  ASSERT_EQ(c.rows.size(), 81u * 14u);

  const hid_t f = H5Fopen((dir / "t.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(string_attr(f, "format"), "hjc-controller-table");
  EXPECT_EQ(string_attr(f, "spec_name"), "reach");
  EXPECT_NE(string_attr(f, "interpolation").find("multilinearly in x, linearly in t"), std::string::npos);
  EXPECT_EQ(string_attr(f, "control_set"), "box [-1, 1]");
  EXPECT_EQ(string_dataset(f, "control_names"), std::vector<std::string>{"u"});
  EXPECT_EQ(string_dataset(f, "disturbance_names"), std::vector<std::string>{"d"});
  EXPECT_EQ(string_dataset(f, "grid/names"), std::vector<std::string>{"x"});
  const auto xs = read_doubles(f, "grid/points/x");
  ASSERT_EQ(xs.size(), 81u);
  std::size_t row = 0;
  const double expect_from[2] = {0.0, 1.5}, expect_until[2] = {1.5, 3.0}, expect_stage[2] = {2, 1};
  for (int s = 0; s < 2; ++s) {
    const std::string g = "stages/" + std::to_string(s);
    const hid_t grp = H5Gopen2(f, g.c_str(), H5P_DEFAULT);
    EXPECT_EQ(number_attr(grp, "stage"), expect_stage[s]);
    EXPECT_EQ(number_attr(grp, "acts_from"), expect_from[s]);
    EXPECT_EQ(number_attr(grp, "acts_until"), expect_until[s]);
    H5Gclose(grp);
    const auto times = read_doubles(f, g + "/times");
    ASSERT_EQ(times.size(), 7u);
    EXPECT_EQ(dims_of(f, g + "/u"), (std::vector<hsize_t>{7, 81, 1}));
    EXPECT_EQ(dims_of(f, g + "/d"), (std::vector<hsize_t>{7, 81, 1}));
    const auto u = read_doubles(f, g + "/u"), d = read_doubles(f, g + "/d");
    for (std::size_t k = 0; k < times.size(); ++k)
      for (std::size_t i = 0; i < 81; ++i, ++row) {
        ASSERT_LT(row, c.rows.size());
        EXPECT_EQ(c.rows[row][0], times[k]);
        EXPECT_EQ(c.rows[row][1], expect_stage[s]);
        EXPECT_EQ(c.rows[row][2], xs[i]);
        EXPECT_EQ(c.rows[row][3], u[k * 81 + i]) << g << " k " << k << " i " << i;
        EXPECT_EQ(c.rows[row][4], d[k * 81 + i]) << g << " k " << k << " i " << i;
      }
  }
  EXPECT_EQ(row, c.rows.size());
  H5Fclose(f);
}

// Each row is the in-process controller at that node and time, following
// the stage the row names; where that is the answer chain's stage acting at
// t (Solution::control, another path through the library) it agrees too,
// and the stages act on [0, 1.5) and [1.5, 3]. The known control holds on
// both slices.
TEST(Export, RowsAreTheInProcessController) {
  auto dir = scratch_dir("export_in_process");
  const auto h5 = compiled(dir, "slices", kSlices, "reach");
  ASSERT_EQ(run_hjc("export " + q(h5) + " --controller -o " + q(dir / "t.csv"), dir).rc, 0);
  const Csv c = read_csv(dir / "t.csv");
  ASSERT_EQ(c.rows.size(), 81u * 14u);
  const hjc::Solution sol = hjc::Solution::load(h5.string());
  const hjc::PlanController controller(sol);
  std::map<int, std::set<double>> times_of;
  std::size_t same_as_answer_chain = 0, known = 0;
  for (const auto& row : c.rows) {
    const double t = row[0];
    const auto stage = static_cast<std::size_t>(row[1]) - 1;
    const std::vector<double> x{row[2]};
    times_of[static_cast<int>(row[1])].insert(t);
    const hjc::ControlMode mode{{hjc::ControlTask{stage, 0.0, false}}};
    EXPECT_EQ(controller.control(mode, x, t)[0], row[3]) << "t = " << t << ", x = " << x[0];
    EXPECT_EQ(controller.disturbance(mode, x, t)[0], row[4]) << "t = " << t << ", x = " << x[0];
    if (sol.answer_stage_at(t) == stage) {
      ++same_as_answer_chain;
      EXPECT_EQ(sol.control(x, t)[0], row[3]) << "t = " << t << ", x = " << x[0];
      EXPECT_EQ(sol.disturbance(x, t)[0], row[4]) << "t = " << t << ", x = " << x[0];
    }
    // net speed toward the target: 0.75 before t = 1.5, 0.25 after
    const double reach = t < 1.5 ? 0.75 * (1.5 - t) + 0.25 * 1.5 : 0.25 * (3.0 - t);
    if (std::abs(x[0] - 2.0) > 0.5 + reach + 0.2) {
      ++known;
      EXPECT_EQ(row[3], sign(2.0 - x[0])) << "t = " << t << ", x = " << x[0];
      EXPECT_EQ(row[4], -0.25 * sign(2.0 - x[0])) << "t = " << t << ", x = " << x[0];
    }
  }
  // every row but the 81 of stage 2 at its end, t = 1.5, where stage 1 acts
  EXPECT_EQ(same_as_answer_chain, 81u * 13u);
  EXPECT_GT(known, 400u);
  EXPECT_EQ(*times_of[2].begin(), 0.0);
  EXPECT_EQ(*times_of[2].rbegin(), 1.5);
  EXPECT_EQ(*times_of[1].begin(), 1.5);
  EXPECT_EQ(*times_of[1].rbegin(), 3.0);
}

// Independently of the controller's code: u* and d* recomputed from the
// value file's stored V alone, as docs/export.md defines them (G = speed(t)
// > 0 and U = [-1, 1]: u* = sign of the central difference of V at the node,
// one-sided at the ends, 0 on a tie; d* = -0.25 times that sign). Every row
// of the .h5 table matches. Negative controls: the same check with a
// forward difference, or with V of the next stored time, finds rows that
// differ, so it can fail.
TEST(Export, RowsAreTheArgmaxOfTheStoredValuesCentralDifferences) {
  auto dir = scratch_dir("export_from_values");
  const auto h5 = compiled(dir, "slices", kSlices, "reach");
  auto r = run_hjc("export " + q(h5) + " --controller -o " + q(dir / "t.h5"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  const hjc::rt::ValueFile vf = hjc::rt::read_value_file(h5.string());
  ASSERT_EQ(vf.axes.size(), 1u);
  const std::size_t n = vf.axes[0].nodes;
  ASSERT_EQ(n, 81u);
  /// sign of V's difference at node i: central, one-sided at the ends (forward: V[i+1] - V[i])
  auto slope = [&](const std::vector<double>& v, std::size_t i, bool forward) {
    if (forward) return i + 1 < n ? v[i + 1] - v[i] : v[i] - v[i - 1];
    if (i == 0) return v[1] - v[0];
    if (i + 1 == n) return v[i] - v[i - 1];
    return v[i + 1] - v[i - 1];
  };
  auto snapshot = [&](std::size_t stage, double t) -> const std::vector<double>* {
    for (const auto& sn : vf.stages.at(stage).snapshots)
      if (sn.time == t) return &sn.values;
    return nullptr;
  };
  const hid_t f = H5Fopen((dir / "t.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  std::size_t rows = 0, ties = 0, mismatches = 0, forward_mismatches = 0, later_mismatches = 0;
  for (int j = 0; j < 2; ++j) {
    const std::string g = "stages/" + std::to_string(j);
    const hid_t grp = H5Gopen2(f, g.c_str(), H5P_DEFAULT);
    const auto stage = static_cast<std::size_t>(number_attr(grp, "stage")) - 1;
    H5Gclose(grp);
    const auto times = read_doubles(f, g + "/times");
    const auto u = read_doubles(f, g + "/u"), d = read_doubles(f, g + "/d");
    for (std::size_t k = 0; k < times.size(); ++k) {
      const std::vector<double>* v = snapshot(stage, times[k]);
      ASSERT_NE(v, nullptr) << "no snapshot of stage " << stage + 1 << " at t = " << times[k];
      const std::vector<double>* later = k + 1 < times.size() ? snapshot(stage, times[k + 1]) : nullptr;
      for (std::size_t i = 0; i < n; ++i, ++rows) {
        const double s = sign(slope(*v, i, false));
        ties += s == 0.0;
        const bool ok = u[k * n + i] == s && d[k * n + i] == -0.25 * s;
        if (!ok) {
          ++mismatches;
          ADD_FAILURE() << g << " t = " << times[k] << " node " << i << ": u " << u[k * n + i] << ", d "
                        << d[k * n + i] << ", the central difference's sign " << s;
        }
        forward_mismatches += u[k * n + i] != sign(slope(*v, i, true));
        if (later) later_mismatches += u[k * n + i] != sign(slope(*later, i, false));
      }
    }
  }
  H5Fclose(f);
  EXPECT_EQ(rows, 81u * 14u);
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(ties, 0u);  // x = 2, V's peak by symmetry: u* is U's centre there
  EXPECT_GT(forward_mismatches, 0u);
  EXPECT_GT(later_mismatches, 0u);
}

// What `hjc simulate` applies at its first sample, started at a grid node at
// t = 0 (the loop's own path through the controller, with d = 0), is the
// table's u at that node and time: at nodes far from the target on both
// sides, at V's peak x = 2 (a tie: U's centre), near it, and at both ends of
// the grid.
TEST(Export, SimulateAppliesTheTablesControlAtNodes) {
  auto dir = scratch_dir("export_simulate");
  const auto h5 = compiled(dir, "reach", kReach, "reach");
  ASSERT_EQ(run_hjc("export " + q(h5) + " --controller -o " + q(dir / "t.csv"), dir).rc, 0);
  const Csv c = read_csv(dir / "t.csv");
  ASSERT_EQ(c.rows.size(), 81u * 13u);
  std::set<double> seen;
  for (std::size_t i : {0u, 7u, 40u, 55u, 59u, 60u, 61u, 64u, 72u, 80u}) {
    const auto& row = c.rows[i];  // t = 0: the first 81 rows
    ASSERT_EQ(row[0], 0.0);
    // the node as the CSV prints it: the shortest text that reads back to the same double
    const std::string x = fmt::format("{}", row[2]);
    SCOPED_TRACE("x = " + x);
    auto r = run_hjc("simulate " + q(h5) + " --from x=" + x + " --disturbance zero -o " + q(dir / "trace.csv"), dir);
    ASSERT_EQ(r.rc, 0) << r.err;
    const Csv trace = read_csv(dir / "trace.csv");
    ASSERT_FALSE(trace.rows.empty());
    const auto col = [&](const std::string& name) {
      const auto it = std::find(trace.header.begin(), trace.header.end(), name);
      EXPECT_NE(it, trace.header.end()) << name;
      return static_cast<std::size_t>(it - trace.header.begin());
    };
    EXPECT_EQ(trace.rows[0][col("t")], 0.0);
    EXPECT_EQ(trace.rows[0][col("x")], row[2]);
    EXPECT_EQ(trace.rows[0][col("u[0]")], row[3]);
    seen.insert(row[3]);
  }
  // the nodes chosen see all three: toward the target from both sides, and the tie at its centre
  EXPECT_EQ(seen, (std::set<double>{-1.0, 0.0, 1.0}));
}

// The .h5 table follows the value file's conventions: every dataset
// checksummed (u and d with Fletcher-32 on each chunk, the small datasets
// too), strings fixed-length, the 1.8 file format's checksummed headers. A
// byte flipped inside a chunk of u is then a read error, not a wrong u.
TEST(Export, Hdf5TableIsChecksummedAsAValueFileIs) {
  auto dir = scratch_dir("export_checksums");
  const auto h5 = compiled(dir, "reach", kReach, "reach");
  const auto table = dir / "t.h5";
  ASSERT_EQ(run_hjc("export " + q(h5) + " --controller -o " + q(table), dir).rc, 0);
  haddr_t address = 0;
  hsize_t bytes = 0;
  {
    const hid_t f = H5Fopen(table.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    H5F_info2_t info{};
    ASSERT_GE(H5Fget_info2(f, &info), 0);
    EXPECT_GE(info.super.version, 2u);  // superblock v2+: checksummed (libver bounds V110)
    for (const char* name : {"stages/0/u", "stages/0/d", "stages/0/times", "control_names", "disturbance_names",
                             "grid/names", "grid/points/x", "grid/lower"})
      EXPECT_TRUE(has_fletcher32(f, name)) << name;
    for (const char* name : {"control_names", "disturbance_names", "grid/names"}) {
      bool fixed = false;
      (void)string_dataset(f, name, &fixed);
      EXPECT_TRUE(fixed) << name;
    }
    const hid_t a = H5Aopen(f, "spec_text", H5P_DEFAULT);
    const hid_t type = H5Aget_type(a);
    EXPECT_EQ(H5Tis_variable_str(type), 0);
    H5Tclose(type);
    H5Aclose(a);
    // the chunk of u at t index 6 (one chunk a time)
    const hid_t ds = H5Dopen2(f, "stages/0/u", H5P_DEFAULT);
    const hsize_t at[3] = {6, 0, 0};
    unsigned mask = 0;
    ASSERT_GE(H5Dget_chunk_info_by_coord(ds, at, &mask, &address, &bytes), 0);
    EXPECT_GT(bytes, 4u);
    H5Dclose(ds);
    H5Fclose(f);
  }
  const auto u_of = [&](const fs::path& p, herr_t* rc) {
    const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(f, "stages/0/u", H5P_DEFAULT);
    std::vector<double> v(13 * 81);
    H5E_BEGIN_TRY { *rc = H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()); }
    H5E_END_TRY;
    H5Dclose(ds);
    H5Fclose(f);
    return v;
  };
  herr_t rc = -1;
  (void)u_of(table, &rc);
  EXPECT_GE(rc, 0);  // the intact file reads
  const auto damaged = dir / "damaged.h5";
  fs::copy_file(table, damaged);
  {
    std::fstream io(damaged, std::ios::in | std::ios::out | std::ios::binary);
    io.seekg(static_cast<std::streamoff>(address + bytes / 2));
    const char byte = static_cast<char>(io.get() ^ 0x5a);
    io.seekp(static_cast<std::streamoff>(address + bytes / 2));
    io.put(byte);
  }
  (void)u_of(damaged, &rc);
  EXPECT_LT(rc, 0) << "a damaged chunk of u read without an error";
}

// Under a file size limit (ulimit -f; hjc ignores SIGXFSZ) a table that fits
// once compressed is written, the same as without the limit, although its
// uncompressed bound is over the limit; one that does not fit is the clear
// error, as for a value file, with no file left (.h5 and .csv alike).
TEST(Export, FileSizeLimit) {
  auto dir = scratch_dir("export_ulimit");
  // 201 x 201 nodes, 13 times: 8.4 MB of u and d uncompressed, mostly +-1 and +-0.5
  const std::string plane = R"(system sled {
  state {
    x in [-4, 4] nodes 201
    y in [-1, 1] nodes 201
  }
  control     u in [-1, 1]
  disturbance d in [-0.5, 0.5]
  dynamics {
    x' = u + d
    y' = 0
  }
}
pred goal = 0.5 - abs(x - 2)
spec reach = F[0,3] goal
)";
  const auto h5 = compiled(dir, "sled", plane, "reach");
  const auto export_under = [&](const std::string& limit_kib, const fs::path& out) {
    const std::string cmd = "bash -c \"ulimit -f " + limit_kib + "; exec '" + std::string(HJC_EXE) + "' export '" +
                            h5.string() + "' --controller --threads 2 -o '" + out.string() + "'\" >/dev/null 2>'" +
                            (dir / "err.txt").string() + "'";
    const int status = std::system(cmd.c_str());
    return std::make_pair(status, slurp(dir / "err.txt"));
  };
  const auto free_out = dir / "free.h5", fits = dir / "fits.h5", over = dir / "over.h5", over_csv = dir / "over.csv";
  auto [status, err] = export_under("unlimited", free_out);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << err;
  const auto free_bytes = fs::file_size(free_out);
  ASSERT_LT(free_bytes, 3u << 20);  // compressed far below its 8.4 MB bound
  std::tie(status, err) = export_under("4096", fits);  // KiB: 4 MiB, under the bound
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal: " << err;
  ASSERT_EQ(WEXITSTATUS(status), 0) << err;
  {
    const hid_t a = H5Fopen(free_out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), b = H5Fopen(fits.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(a, 0);
    ASSERT_GE(b, 0);
    EXPECT_EQ(read_doubles(a, "stages/0/u"), read_doubles(b, "stages/0/u"));
    EXPECT_EQ(read_doubles(a, "stages/0/d"), read_doubles(b, "stages/0/d"));
    H5Fclose(a);
    H5Fclose(b);
  }
  for (const auto& out : {over, over_csv}) {
    SCOPED_TRACE(out.string());
    std::tie(status, err) = export_under("512", out);  // KiB
    ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal: " << err;
    EXPECT_EQ(WEXITSTATUS(status), 1) << err;
    EXPECT_EQ(err.rfind("hjc export: error: " + out.string() + ": cannot write", 0), 0u) << err;
    EXPECT_NE(err.find("File too large: it needs more than the file size limit (ulimit -f) of 524288 bytes"),
              std::string::npos)
        << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_FALSE(fs::exists(out));
  }
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

// A hand-over at a target, a memory of reach tasks, a commitment at a max
// and a state formula cannot be one table of (x, t): refused with the
// reason, no file, an older file intact; one stage alone is exported.
TEST(Export, PlansWhoseStageDependsOnThePathAreRefused) {
  auto dir = scratch_dir("export_refused");
  struct Case {
    std::string spec, extra, why;
  };
  const std::vector<Case> cases = {
      {"seq", "", "stage 2 hands over to stage 1 when the state reaches its target, at a time that depends on the path"},
      {"both", "", "stage 2 hands over to stage 1 when the state reaches its target"},
      {"either", "--bound under",
       "its answer V(x, 0) = max(V1(x, 0), V2(x, 0)) reads stages 1 and 2, and the controller commits at t = 0 to the "
       "one with the largest value at the start"},
      {"visit", "", "is the memory state {} of a conjunction of reach tasks"},
      {"now", "", "the spec `now` is a state formula"},
  };
  for (const auto& cs : cases) {
    SCOPED_TRACE(cs.spec);
    const auto h5 = compiled(dir, cs.spec, kShapes, cs.spec, cs.extra);
    const auto out = dir / (cs.spec + ".csv");
    std::ofstream(out) << "an older file";
    const auto before = files_in(dir);
    auto r = run_hjc("export " + q(h5) + " --controller -o " + q(out), dir);
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_EQ(r.err.rfind("hjc export: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(cs.why), std::string::npos) << r.err;
    if (cs.spec != "now") {
      EXPECT_NE(r.err.find("export one stage with --stage K"), std::string::npos) << r.err;
    }
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(slurp(out), "an older file");
    EXPECT_EQ(files_in(dir), before);
  }
  // the hand-over's stages one at a time: stage 1 in its own clock (solved once, [0, 2]), stage 2 on [0, 3]
  const auto seq = dir / "seq.h5";
  auto r = run_hjc("export " + q(seq) + " --controller --stage 1 -o " + q(dir / "seq1.csv"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("stage 1 alone, t in [0, 2] (its own clock: the time since the hand-over into it)"),
            std::string::npos)
      << r.out;
  const Csv c1 = read_csv(dir / "seq1.csv");
  EXPECT_EQ(c1.rows.size(), 81u * 9u);
  std::size_t toward_home = 0;
  for (const auto& row : c1.rows)  // stage 1 is F[0,2] home: toward x = -2 from afar
    if (std::abs(row[2] + 2.0) > 0.5 + 0.5 * (2.0 - row[0]) + 0.2) {
      ++toward_home;
      EXPECT_EQ(row[3], sign(-2.0 - row[2])) << row[0] << " " << row[2];
    }
  EXPECT_GT(toward_home, 300u);
  r = run_hjc("export " + q(seq) + " --controller --stage 2 -o " + q(dir / "seq2.h5"), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("81 nodes x 13 times = 1053 rows"), std::string::npos) << r.out;
  r = run_hjc("export " + q(seq) + " --controller --stage 3 -o " + q(dir / "seq3.csv"), dir);
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(r.err, "hjc export: error: --stage 3: the plan has 2 stages (hjc plan lists them)\n");
  EXPECT_FALSE(fs::exists(dir / "seq3.csv"));
}

// Usage errors exit 2, input errors 1; one line each, naming the place;
// nothing is written, an older file stays as it was.
TEST(Export, BadArgumentsAreOneLineErrorsAndLeaveNoFile) {
  auto dir = scratch_dir("export_errors");
  const auto h5 = compiled(dir, "reach", kReach, "reach");
  fs::create_directories(dir / "folder.csv");
  std::ofstream(dir / "readonly.csv") << "kept";
  fs::permissions(dir / "readonly.csv", fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  const std::string f = q(h5);
  struct Case {
    std::string args;
    int rc;
    std::string err;
  };
  const std::vector<Case> cases = {
      {f + " -o " + q(dir / "t.csv"), 2,
       "hjc export: error: say what to export: --controller (the optimal control u* and the worst disturbance d* at "
       "every grid node and stored time)\n"},
      {f + " --controller -o " + q(dir / "t.txt"), 2,
       "hjc export: error: -o " + (dir / "t.txt").string() +
           ": '.txt' is not a format of tables; write the table to a .h5 file (HDF5: arrays per stage with the grid) "
           "or a .csv file (one row per node and time)\n"},
      {f + " --controller -o " + q(dir / "table"), 2,
       "hjc export: error: -o " + (dir / "table").string() + ": the name has no extension; write the table to a .h5 "
       "file (HDF5: arrays per stage with the grid) or a .csv file (one row per node and time)\n"},
      {f + " --controller", 2, "hjc export: error: --output is required\n"},
      {f + " --controller -o " + q(dir / "t.csv") + " --max-rows 0", 2,
       "hjc export: error: --max-rows: 0 is not a positive whole number\n"},
      // (the size: the grid's coordinates printed as they round, which -march=native may change)
      {f + " --controller -o " + q(dir / "t.csv") + " --max-rows 1000", 1,
       "hjc export: error: the table has 1053 rows (81 nodes x 13 times), up to * KiB as CSV: more than --max-rows "
       "1000; export one stage (--stage K), compile with fewer nodes or snapshots (--nodes, --every), or raise "
       "--max-rows\n"},
      {q(dir / "none.h5") + " --controller -o " + q(dir / "t.csv"), 1,
       "hjc export: error: " + (dir / "none.h5").string() + ": no such file\n"},
      {f + " --controller -o " + q(dir / "no" / "such" / "t.csv"), 1,
       "hjc export: error: " + (dir / "no" / "such" / "t.csv").string() + ": cannot write in " +
           (dir / "no" / "such").string() + ": No such file or directory\n"},
      {f + " --controller -o " + q(dir / "no" / "such" / "t.h5"), 1,
       "hjc export: error: " + (dir / "no" / "such" / "t.h5").string() + ": cannot write in " +
           (dir / "no" / "such").string() + ": No such file or directory\n"},
      {f + " --controller -o " + q(dir / "folder.csv"), 1,
       "hjc export: error: " + (dir / "folder.csv").string() +
           " is a directory: it is not replaced; write to a file name\n"},
      {f + " --controller -o " + f, 1,
       "hjc export: error: -o " + h5.string() +
           ": that is the value file being exported; write the table to another name\n"},
      {f + " --controller -o " + q(dir / "readonly.csv"), 1,
       "hjc export: error: " + (dir / "readonly.csv").string() +
           " is read-only: it is not replaced (--force replaces it)\n"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const auto before = files_in(dir);
    auto r = run_hjc("export " + c.args, dir);
    EXPECT_EQ(r.rc, c.rc) << r.err;
    if (c.rc == 2 && c.err == "hjc export: error: --output is required\n") {
      EXPECT_EQ(r.err.rfind("hjc export: error: --output is required", 0), 0u) << r.err;
    } else if (const auto star = c.err.find('*'); star != std::string::npos) {
      EXPECT_EQ(r.err.substr(0, star), c.err.substr(0, star)) << r.err;
      EXPECT_TRUE(r.err.ends_with(c.err.substr(star + 1))) << r.err;
    } else {
      EXPECT_EQ(r.err, c.err);
    }
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(files_in(dir), before);
  }
  EXPECT_EQ(slurp(dir / "readonly.csv"), "kept");
  // --force replaces the read-only file
  auto r = run_hjc("export " + f + " --controller -o " + q(dir / "readonly.csv") + " --force", dir);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(read_csv(dir / "readonly.csv").rows.size(), 1053u);
  // a folder the user may not write in (root may write anywhere: skipped then)
  if (::geteuid() != 0) {
    fs::create_directories(dir / "locked");
    fs::permissions(dir / "locked", fs::perms::owner_read | fs::perms::owner_exec);
    r = run_hjc("export " + f + " --controller -o " + q(dir / "locked" / "t.h5"), dir);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("cannot write in " + (dir / "locked").string() + ": Permission denied"), std::string::npos)
        << r.err;
    fs::permissions(dir / "locked", fs::perms::owner_all);
    EXPECT_TRUE(fs::is_empty(dir / "locked"));
  }
}

// SIGINT, SIGTERM and SIGHUP while the table is written: exit 130, no
// temporary file, an older table intact.
TEST(Export, SignalsLeaveNoTemporaryFile) {
  auto dir = scratch_dir("export_signal");
  // 101^2 nodes and 301 times: about three million rows, seconds to write on one thread
  const std::string plane = R"(system boat {
  state {
    x in [-4, 4] nodes 101
    y in [-4, 4] nodes 101
  }
  control     u[2] in ball(center = 0, radius = 1)
  disturbance d[2] in ball(center = 0, radius = 0.5)
  dynamics {
    x' = u[0] + d[0]
    y' = u[1] + d[1]
  }
}
pred goal = 0.5 - norm(x - 2, y)
spec dock = F[0,3] goal
)";
  const auto stl = dir / "boat.stl", h5 = dir / "boat.h5";
  std::ofstream(stl) << plane;
  auto r = run_hjc("compile " + q(stl) + " --every 0.01 --threads 2 -q -o " + q(h5), dir);
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* ext : {".csv", ".h5"})
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      SCOPED_TRACE(std::string(ext) + " " + strsignal(sig));
      const auto out = dir / (std::string("table") + ext);
      std::ofstream(out) << "an older table";
      const std::string tmp_prefix = "." + out.filename().string() + ".tmp";
      auto temporary_exists = [&] {
        for (const auto& e : fs::directory_iterator(dir))
          if (e.path().filename().string().rfind(tmp_prefix, 0) == 0) return true;
        return false;
      };
      pid_t pid = fork();
      ASSERT_GE(pid, 0);
      if (pid == 0) {
        std::freopen((dir / "stderr.txt").c_str(), "w", stderr);
        std::freopen((dir / "stdout.txt").c_str(), "w", stdout);
        execl(HJC_EXE, HJC_EXE, "export", h5.c_str(), "--controller", "--threads", "1", "-o", out.c_str(),
              static_cast<char*>(nullptr));
        _exit(127);
      }
      const auto started = std::chrono::steady_clock::now();
      while (!temporary_exists() && std::chrono::steady_clock::now() - started < std::chrono::seconds(60))
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      ASSERT_TRUE(temporary_exists()) << slurp(dir / "stderr.txt");
      kill(pid, sig);
      int status = 0;
      waitpid(pid, &status, 0);
      ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping cleanly";
      EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(dir / "stderr.txt");
      EXPECT_EQ(slurp(dir / "stderr.txt"), "hjc export: interrupted; " + out.string() + " was not written\n");
      EXPECT_FALSE(temporary_exists());
      EXPECT_EQ(slurp(out), "an older table");
    }
}
