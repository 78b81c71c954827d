"""tricept.History (issue 57, docs/history.md): the same database and documents as the command
line's `history`, the trend as arrays, and two threads adding at once."""
import json
import subprocess
import threading

import numpy as np
import pytest

import tricept
from conftest import CLI, DATA, assert_same_document

FULL = str(DATA / "tricept-full.yaml")


def calibrated(tmp_path, seed, truth=None):
    meas, out = tmp_path / f"m{seed}.csv", tmp_path / f"c{seed}.yaml"
    subprocess.run([CLI, "simulate", "--config", FULL, "--truth", str(truth or DATA / "tricept-full-deviated.yaml"), "--poses", "120",
                    "--seed", str(seed), "--out", str(meas)], check=True, capture_output=True)
    subprocess.run([CLI, "calibrate", str(meas), "--config", FULL, "--force", "--out", str(out)], check=True, capture_output=True)
    return out


def test_history_equals_the_cli_and_gives_arrays(tmp_path):
    db = tmp_path / "h.sqlite"
    h = tricept.History(db)
    with pytest.warns(tricept.TriceptWarning, match="made"):
        first = h.add(calibrated(tmp_path, 1), "M1", "2026-01-01")
    assert first == 1
    assert h.add(calibrated(tmp_path, 2), "M1", "2026-02-01") == 2
    assert h.add(calibrated(tmp_path, 3), "M1", "2026-03-01T08:30") == 3
    assert [r["id"] for r in h.records("M1")] == [1, 2, 3]
    assert h.records("M1", payload=True)[0]["payload"]["kind"] == "calibration"
    t = h.trend("M1", spec_um=30)
    p = subprocess.run([CLI, "history", "trend", "--json", "--machine", "M1", "--db", str(db), "--spec-um", "30"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    cli = json.loads(p.stdout)["trend"]
    assert_same_document(t.document["trend"], cli)
    assert t.dates.dtype == np.dtype("datetime64[m]") and str(t.dates[2]) == "2026-03-01T08:30"
    assert list(t.records) == [1, 2, 3]
    z = t.deviations["base.A.z"]
    assert z["value"].shape == (3,) and np.all(z["standard_uncertainty"] > z["standard_uncertainty_fit"])
    assert len(t.changes) == 2 and set(t.rates) == {r["name"] for r in cli["drift"]["rates"]}
    assert t.next_calibration["computed"]
    h.remove(2)
    assert h.show(2)["removed"] is not None
    assert [r["id"] for r in h.records("M1")] == [1, 3]


def test_history_refusals_name_python_arguments(tmp_path):
    h = tricept.History(tmp_path / "none.sqlite")
    with pytest.raises(ValueError, match="no such file"):
        h.records()
    with pytest.raises(ValueError, match="give machine"):
        tricept.History(tmp_path / "x.sqlite").add(calibrated(tmp_path, 4), "")
    with pytest.raises(ValueError, match="is no such day"):
        tricept.History(tmp_path / "x.sqlite").add(calibrated(tmp_path, 4), "M", "2026-02-30")


def test_two_threads_adding_at_once_lose_nothing(tmp_path):
    # Each thread its own History over the same file, 20 records each (distinct documents).
    db = tmp_path / "t.sqlite"
    files = []
    for k in range(40):
        f = tmp_path / f"v{k}.json"
        f.write_text('{"command": "validate", "validation": {"mean_d2": %d}}' % k)
        files.append(f)
    errors = []

    def add(part):
        try:
            h = tricept.History(db)
            for f in part:
                h.add(f, "M", "2026-01-01")
        except Exception as e:  # noqa: BLE001 - the test reports it
            errors.append(e)

    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tricept.TriceptWarning)
        threads = [threading.Thread(target=add, args=(files[i::2],)) for i in range(2)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
    assert not errors
    records = tricept.History(db).records("M")
    assert len(records) == 40 and len({r["id"] for r in records}) == 40
