#pragma once
/// \file
/// Child processes (gnuplot for `maps`, Chromium for `report --pdf`): found on PATH, started with
/// posix_spawn in a process group of their own (no shell: no quoting), waited for by polling, so
/// that SIGINT or SIGTERM to tricept-unc ends the child's whole group too and the caller's
/// temporary files go as the stack unwinds.
#include <string>
#include <vector>

namespace tricept::app {

/// The first executable `name` in a folder of PATH ("" if none; an empty entry is ".").
std::string find_on_path(const std::string& name);

struct ProcessOptions {
  std::string folder;                   ///< working folder ("": this process's)
  std::string stdout_path = "/dev/null";  ///< relative paths are in `folder`
  std::string stderr_path = "/dev/null";
};

/// Runs `program` (a path) with `args` and waits. Returns its exit status, 128 + the signal that
/// ended it, or -1 when it could not be started. On SIGINT or SIGTERM to this process, sends
/// SIGTERM to the child's process group, waits for the child, and throws Interrupted.
int run_process(const std::string& program, const std::vector<std::string>& args, const ProcessOptions& options = {});

}  // namespace tricept::app
