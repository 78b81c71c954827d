#pragma once
/// \file
/// The command line of tricept-unc (cli.cpp, CLI11): each subcommand's options bound to its
/// analysis' options (app/analyses.hpp), the analysis called, its result printed.

namespace tricept::cli {

/// The command line: parses argv and, when `run_actions`, runs the chosen subcommand. Returns the
/// exit code (docs/cli.md, "Exit codes"); never throws.
int run_cli(int argc, const char* const* argv, bool run_actions = true);

}  // namespace tricept::cli
