#pragma once
// Running tricept-unc as a user does, for the CLI tests: exit code, stdout, stderr.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace tricept::test {
/// This test process's own folder under $TMPDIR (or /tmp), made on first use and removed with
/// everything in it when the process exits normally: a test run leaves nothing behind.
inline const std::string& scratch_dir() {
  struct Dir {
    std::string path;
    Dir() {
      const char* tmp = std::getenv("TMPDIR");
      std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/tricept-test-XXXXXX";
      if (::mkdtemp(pattern.data()) == nullptr) {
        std::perror("tricept tests: mkdtemp");
        std::abort();
      }
      path = pattern;
    }
    ~Dir() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Dir dir;
  return dir.path;
}

/// A path in scratch_dir(): `name` may be a file or a folder to be made by the caller.
inline std::string scratch_path(const std::string& name) { return scratch_dir() + "/" + name; }

/// The names in a folder, sorted (`.`-names included: staging folders and temporaries show).
inline std::vector<std::string> names_in(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

struct Run {
  int code = -1;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The tricept-unc of this test binary's build: TRICEPT_CLI is its path relative to the binary's
/// folder (tests/CMakeLists.txt), found at run time through /proc/self/exe. So the objects of the
/// suite do not name one build: the sanitizer stage of .ci/run links the first stage's, and they
/// run the instrumented tricept-unc beside them.
inline const std::string& cli_path() {
  static const std::string path = [] {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) {
      std::fprintf(stderr, "tricept tests: /proc/self/exe: %s\n", ec.message().c_str());
      std::abort();
    }
    return (exe.parent_path() / TRICEPT_CLI).lexically_normal().string();
  }();
  return path;
}

/// Runs tricept-unc with `args` (shell words) and captures exit code, stdout and stderr.
inline Run run(const std::string& args) {
  static int counter = 0;
  const std::string base = scratch_path("run-" + std::to_string(counter++));
  const std::string cmd = cli_path() + " " + args + " >" + base + ".out 2>" + base + ".err </dev/null";
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

inline Eigen::MatrixXd matrix(const nlohmann::json& j) {
  Eigen::MatrixXd m(j.size(), j[0].size());
  for (std::size_t i = 0; i < j.size(); ++i)
    for (std::size_t k = 0; k < j[i].size(); ++k) m(i, k) = j[i][k].get<double>();
  return m;
}

inline std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = scratch_path(name);
  std::ofstream(path) << text;
  return path;
}


}  // namespace tricept::test
