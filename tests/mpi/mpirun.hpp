#pragma once
// Running `hjc` under mpirun from a test: the command line, the
// environment Open MPI needs as root, and the files' comparison.

#include "runtime/io/value_file.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <sys/wait.h>

namespace hjc::test {

struct ShellRun {
  int exit_code = -1;
  std::string output;
};

/// Runs a shell command, stdout and stderr together.
inline ShellRun shell(const std::string& cmd) {
  // Open MPI refuses root unless told twice; CI runs as root
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  ShellRun r;
  FILE* pipe = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

inline std::string quoted(const std::string& s) { return "'" + s + "'"; }

inline std::string spec(const std::string& name) { return std::string(HJC_SOURCE_DIR) + "/specs/" + name + ".stl"; }

/// `mpirun --oversubscribe -n P hjc ARGS` (P ranks on however many cores).
inline std::string mpirun(int ranks, const std::string& args) {
  return std::string(HJC_MPIRUN) + " --oversubscribe -n " + std::to_string(ranks) + " " + quoted(HJC_EXE) + " " + args;
}

inline std::string hjc(const std::string& args) { return quoted(HJC_EXE) + " " + args; }

/// A scratch folder of its own per test.
inline std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::path(HJC_BINARY_DIR) / "tests" / "mpi-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Whether two value arrays hold the same bits.
inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

/// The two files hold the same grid and the same values, bit for bit:
/// V(., 0) and every stage's snapshots at the same times.
inline void expect_same_values(const std::string& one, const std::string& split, const std::string& what) {
  const rt::ValueFile a = rt::read_value_file(one), b = rt::read_value_file(split);
  ASSERT_EQ(a.axes.size(), b.axes.size()) << what;
  for (std::size_t k = 0; k < a.axes.size(); ++k) {
    EXPECT_EQ(a.axes[k].nodes, b.axes[k].nodes) << what;
    EXPECT_EQ(a.axes[k].lo, b.axes[k].lo) << what;
  }
  EXPECT_TRUE(same_bits(a.answer.values, b.answer.values)) << what << ": V(., 0) differs";
  ASSERT_EQ(a.stages.size(), b.stages.size()) << what;
  for (std::size_t s = 0; s < a.stages.size(); ++s) {
    ASSERT_EQ(a.stages[s].snapshots.size(), b.stages[s].snapshots.size()) << what << ", stage " << s;
    for (std::size_t i = 0; i < a.stages[s].snapshots.size(); ++i) {
      EXPECT_EQ(a.stages[s].snapshots[i].time, b.stages[s].snapshots[i].time) << what;
      EXPECT_TRUE(same_bits(a.stages[s].snapshots[i].values, b.stages[s].snapshots[i].values))
          << what << ": stage " << s << " at t = " << a.stages[s].snapshots[i].time << " differs";
    }
  }
  for (std::size_t s = 0; s < a.stages.size(); ++s) {  // a stage of an unbounded window: how it converged
    ASSERT_EQ(a.stages[s].converged.has_value(), b.stages[s].converged.has_value()) << what << ", stage " << s;
    if (!a.stages[s].converged) continue;
    const auto &ca = *a.stages[s].converged, &cb = *b.stages[s].converged;
    EXPECT_EQ(ca.time, cb.time) << what;
    EXPECT_EQ(ca.residual, cb.residual) << what;
    EXPECT_EQ(ca.largest_change, cb.largest_change) << what;
    EXPECT_EQ(ca.zero_set_time, cb.zero_set_time) << what;
    EXPECT_TRUE(same_bits(a.stages[s].residual, b.stages[s].residual)) << what << ": stage " << s << "'s residual";
  }
  EXPECT_EQ(a.plan_json, b.plan_json) << what;
}

}  // namespace hjc::test
