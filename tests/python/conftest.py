"""Shared fixtures of the Python tests: the module from the build tree (PYTHONPATH, set by ctest),
the command line it must agree with (TRICEPT_CLI) and the configs (TRICEPT_DATA)."""
import json
import os
import subprocess
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest

import tricept

DATA = Path(os.environ.get("TRICEPT_DATA", Path(__file__).resolve().parents[2] / "data"))
CLI = os.environ.get("TRICEPT_CLI", "tricept-unc")


def run_cli(*args, check_codes=(0,)):
    """The command line's JSON document for `args` (with --json)."""
    args = [str(a) for a in args]
    # --json right after the subcommand: after a "--" it would be a positional argument.
    p = subprocess.run([CLI, args[0], "--json", *args[1:]], capture_output=True, text=True, timeout=300)
    assert p.returncode in check_codes, f"{args}: exit {p.returncode}: {p.stderr}"
    return json.loads(p.stdout)


def assert_same_document(python, cli, path="", skip=()):
    """The module's document equals the command line's: the same keys in the same order and every
    number equal to the bit (numpy arrays against the JSON's nested lists). A result (tricept.Result)
    and its records are compared as the mappings they are, and through their attributes too."""
    if isinstance(cli, Mapping) and not isinstance(cli, dict):
        cli = cli.to_dict()  # two of the module's results
    if isinstance(cli, dict):
        assert isinstance(python, Mapping), path
        if isinstance(python, tricept.Result) or type(python).__name__ == "_Record":
            for k in cli:
                if k.isidentifier() and k not in skip:
                    assert_same_document(getattr(python, k), cli[k], f"{path}.{k}", skip)
        assert list(python) == list(cli), f"{path}: keys {list(python)} != {list(cli)}"
        for k in cli:
            if k in skip:
                continue
            assert_same_document(python[k], cli[k], f"{path}.{k}", skip)
    elif isinstance(python, np.ndarray):
        expected = np.array(cli, dtype=python.dtype)
        assert python.shape == expected.shape, path
        assert np.array_equal(python, expected), f"{path}: {python} != {expected}"
    elif isinstance(cli, list):
        assert isinstance(python, list) and len(python) == len(cli), path
        for i, (a, b) in enumerate(zip(python, cli)):
            assert_same_document(a, b, f"{path}[{i}]", skip)
    else:
        assert type(python) is type(cli) and python == cli, f"{path}: {python!r} != {cli!r}"


#: data/tricept-paper.yaml as a dict (Machine.from_dict).
PAPER = {"machine": {"base_radius": 330.0, "platform_radius": 140.0, "rod_length": [568.0, 858.0],
                     "tool": [0.0, 0.0, 0.0], "joint_angles": [0.0, 120.0, -120.0]},
         "inputs": {"rods": {"tolerance": 0.005, "distribution": "rectangular"},
                    "platform_radius": {"tolerance": 0.010, "distribution": "rectangular"},
                    "base_radius": {"tolerance": 0.010, "distribution": "rectangular"}},
         "workspace": {"cube": {"center": [2.0, 0.0, 685.0], "side": 158.6}}}


@pytest.fixture(scope="session")
def paper():
    return tricept.Machine.paper()


@pytest.fixture(scope="session")
def full():
    return tricept.Machine.from_yaml(str(DATA / "tricept-full.yaml"))
