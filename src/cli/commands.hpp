#pragma once
/// \file
/// The command line (one file per subcommand, like CLI11's subcom_in_files example): each
/// `setup_NAME` registers its subcommand with its options bound to a struct.

#include <CLI/CLI.hpp>

#include "options.hpp"

namespace tricept::cli {

/// The command line: parses argv and, when `run_actions`, runs the chosen subcommand. Returns the
/// exit code (docs/cli.md, "Exit codes"); never throws.
int run_cli(int argc, const char* const* argv, bool run_actions = true);

void setup_ik(CLI::App& app, Action& action);
void setup_fk(CLI::App& app, Action& action);
void setup_point(CLI::App& app, Action& action);
void setup_sweep(CLI::App& app, Action& action);
void setup_maps(CLI::App& app, Action& action);
void setup_cube(CLI::App& app, Action& action);
void setup_mc(CLI::App& app, Action& action);
void setup_budget(CLI::App& app, Action& action);
void setup_certify(CLI::App& app, Action& action);

}  // namespace tricept::cli
