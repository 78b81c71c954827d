#!/usr/bin/env python3
"""The architecture as facts a test can check (docs/architecture.md): the folders of src/ and
the library's include/tricept, and which way their includes run.

    check_layers.py REPOSITORY   exit 0 when every rule holds, else 1 with one line per breach
"""
import re
import sys
from pathlib import Path

root = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parents[2])
src = root / "src"

# A folder's code may include the folders listed (and the library's "tricept/..."), nothing above.
MAY_INCLUDE = {
    "io": {"io"},
    "design": {"design", "io"},
    "render": {"render", "io"},
    "app": {"app", "io", "design", "render"},
    "report": {"report", "app", "io", "render"},
    "cli": {"cli", "app", "io", "report"},
    "python": {"python", "app", "io", "report"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
breaches = []


def sources(folder):
    return sorted(p for p in (src / folder).rglob("*") if p.suffix in (".cpp", ".hpp", ".txx"))


for folder, allowed in MAY_INCLUDE.items():
    for f in sources(folder):
        for header in INCLUDE.findall(f.read_text()):
            top = header.split("/")[0] if "/" in header else None
            if top == "tricept" or top is None and header == "paper_config_text.hpp":
                continue
            if top not in allowed:
                breaches.append(f"{f.relative_to(root)}: includes \"{header}\": {folder}/ may include only "
                                f"{', '.join(sorted(allowed))} (and tricept/)")

# The library includes nothing of the tool's.
for f in sorted((root / "include").rglob("*")):
    if f.suffix in (".hpp", ".txx", ".h"):
        for header in INCLUDE.findall(f.read_text()):
            if not header.startswith("tricept/"):
                breaches.append(f"{f.relative_to(root)}: includes \"{header}\": the library includes only tricept/")

# The command line is in src/cli alone: CLI11 nowhere else, and src/cli holds nothing but it.
for f in sorted(src.rglob("*")):
    if f.suffix not in (".cpp", ".hpp"):
        continue
    text = f.read_text()
    in_cli = f.parent == src / "cli"
    if not in_cli and re.search(r"#\s*include\s+<CLI/", text):
        breaches.append(f"{f.relative_to(root)}: includes CLI11 outside src/cli")
    if not in_cli and re.search(r"\b(run_cli|parse_command_line)\s*\(", text):
        breaches.append(f"{f.relative_to(root)}: calls the command-line parser outside src/cli")
    # No thread-local or global redirection of the config or of the output.
    for name in ("ConfigOverride", "DocumentCapture", "set_invocation", "t_override", "t_capture"):
        if re.search(rf"\b{name}\b", text):
            breaches.append(f"{f.relative_to(root)}: {name}: a redirection of the config or the output")
cli_files = sorted(p.name for p in (src / "cli").iterdir())
if cli_files != ["cli.cpp", "commands.hpp", "main.cpp"]:
    breaches.append(f"src/cli: holds {cli_files}; it holds the command line only (cli.cpp, commands.hpp, main.cpp)")

# Each analysis of the application layer in a file of its own, declared in app/analyses.hpp.
analyses = (src / "app" / "analyses.hpp").read_text()
for name in re.findall(r"^Result (\w+)\([^;{]*\);", analyses, re.M):
    if not (src / "app" / f"{name}.cpp").exists():
        breaches.append(f"src/app/analyses.hpp: {name}: no src/app/{name}.cpp")

for b in breaches:
    print(b)
print(f"check_layers: {len(breaches)} breaches", file=sys.stderr)
sys.exit(1 if breaches else 0)
