#pragma once
/// \file
/// The command line of tricept-unc (cli.cpp, CLI11): each subcommand's options bound to its
/// analysis' options (app/analyses.hpp), the analysis called, its result printed.

#include <string>

namespace tricept::cli {

/// docs/options.md: every command's options, from their field lists (app/option_fields.hpp).
std::string options_markdown();

/// The command line: parses argv and, when `run_actions`, runs the chosen subcommand. Returns the
/// exit code (docs/cli.md, "Exit codes"); never throws.
int run_cli(int argc, const char* const* argv, bool run_actions = true);

}  // namespace tricept::cli
