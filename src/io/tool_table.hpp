#pragma once
/// \file
/// LinuxCNC's tool table (`[EMCIO] TOOL_TABLE`), as `path` and `compensate` read it with
/// `--tool-table FILE` for a program's `G43 Hn` / `G49`: one tool a line,
/// `T<n> P<pocket> [Z<offset>] [D<diameter>] [;comment]`, in mm (LinuxCNC's machine units here,
/// `[TRAJ] LINEAR_UNITS = mm`). Z is the offset LinuxCNC adds along its Z; on a Tricept, whose z
/// points from the base to the work, a tool that reaches L further has Z = -L, and the tool point
/// moves by L along the tool's axis (docs/controller.md, "Tool length along the tool axis": the
/// rule of the LinuxCNC module too).

#include <cstdio>
#include <map>
#include <string>

namespace tricept::app {

struct ToolTable {
  std::string source;              ///< the file's name, for messages
  std::map<int, double> z_offset;  ///< tool number -> its Z offset [mm]
};

/// Reads `path`. Refused with one line `PREFIXPATH:LINE[:COLUMN]: why` (UsageError, exit 2): a
/// line without its T word, a tool number given twice or not a whole number from 0 to 99999, a
/// word that is not a number, an unknown letter, an offset on another axis than Z that is not
/// zero (the module applies the length only), an offset that is not finite or beyond 1000 mm.
ToolTable read_tool_table(const std::string& path, const std::string& prefix);
/// The same from an open FILE (not owned), named `name` in messages (the fuzzer's entry).
ToolTable read_tool_table(std::FILE* file, const std::string& name, const std::string& prefix);

}  // namespace tricept::app
