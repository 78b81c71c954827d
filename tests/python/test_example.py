"""examples/slice_uncertainty.py runs headless and plots what the module computes."""
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

import tricept

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "slice_uncertainty.py"


def test_the_slice_example_computes_and_plots(tmp_path):
    out = tmp_path / "slice.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, str(EXAMPLE), "--grid", "41", "--out", str(out)], capture_output=True, text=True,
                       env=env, timeout=120)
    assert p.returncode == 0, p.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20000
    # Its printed range is the module's over the same grid.
    m = tricept.Machine.paper()
    centre, side = m.workspace_cube
    u = np.linspace(centre[0] - side / 2, centre[0] + side / 2, 41)
    v = np.linspace(centre[1] - side / 2, centre[1] + side / 2, 41)
    U, V = np.meshgrid(u, v)
    Q = np.column_stack([U.ravel(), V.ravel(), np.full(U.size, centre[2])])
    lam = 1e3 * m.uncertainty(Q).largest_standard_uncertainty
    found = re.search(r"largest standard uncertainty ([0-9.]+) \.\. ([0-9.]+) um", p.stdout)
    assert found, p.stdout
    assert float(found.group(1)) == round(lam.min(), 4) and float(found.group(2)) == round(lam.max(), 4)


def test_the_example_refuses_bad_arguments(tmp_path):
    p = subprocess.run([sys.executable, str(EXAMPLE), "--grid", "1", "--out", str(tmp_path / "x.png")],
                       capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    assert p.returncode == 2 and "--grid: at least 2" in p.stderr and not (tmp_path / "x.png").exists()
