#!/usr/bin/env python3
"""Every relative link of README.md and docs/*.md names a file of the repository, and no line
sends the reader to ../shared (a user's clone has nothing beside it). Exit 1 with one line per
broken link."""
import re
import sys
from pathlib import Path

root = Path(sys.argv[1]).resolve()
pages = [root / "README.md"] + sorted((root / "docs").glob("*.md"))
link = re.compile(r"\]\(([^)#\s]+)(#[^)]*)?\)")
broken = []
for page in pages:
    text = page.read_text(encoding="utf-8")
    for n, line in enumerate(text.splitlines(), 1):
        if "../shared" in line:
            broken.append(f"{page.relative_to(root)}:{n}: points outside the repository (../shared)")
        for m in link.finditer(line):
            target = m.group(1)
            if re.match(r"^[a-z]+:", target):  # http:, https:, mailto:
                continue
            path = (page.parent / target).resolve()
            if not path.is_relative_to(root):
                broken.append(f"{page.relative_to(root)}:{n}: link {target} leaves the repository")
            elif not path.exists():
                broken.append(f"{page.relative_to(root)}:{n}: link {target}: no such file")
for b in broken:
    print(b)
print(f"{len(pages)} pages, {len(broken)} broken links")
sys.exit(1 if broken else 0)
