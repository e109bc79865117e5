#pragma once
// Running the `hjc` executable from a test the way a user's shell does.
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace hjc::test {

namespace fs = std::filesystem;

struct RunResult {
  int rc = -1;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A fresh directory under the build tree for one test.
inline fs::path scratch_dir(const std::string& name) {
  fs::path dir = fs::path(HJC_BINARY_DIR) / "tests" / "scratch" / "e2e" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

inline std::string spec_path(const std::string& file) { return std::string(HJC_SOURCE_DIR) + "/specs/" + file; }

/// Runs `hjc <args>` (args are passed through the shell as written).
inline RunResult run_hjc(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + HJC_EXE + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  int status = std::system(cmd.c_str());
  RunResult r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

/// `hjc eval FILE --at POINT --json [extra]` parsed.
inline nlohmann::json eval_json(const fs::path& file, const std::string& point, const fs::path& dir,
                                const std::string& extra = "") {
  auto r = run_hjc("eval '" + file.string() + "' --at " + point + " --json " + extra, dir);
  if (r.rc != 0) throw std::runtime_error("hjc eval failed: " + r.err);
  return nlohmann::json::parse(r.out);
}

/// The Debian interpreter, which python3-h5py serves (a pyenv shim may shadow it on PATH).
inline std::string python3() { return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

}  // namespace hjc::test
