"""The stiffness through the module (Machine.stiffness, Machine.stiffness_analysis) equals the
command line's `stiffness --json` to the bit (docs/stiffness.md)."""
import numpy as np
import pytest

import tricept
from conftest import DATA, assert_same_document, run_cli

CONFIG = str(DATA / "tricept-stiffness.yaml")
POINTS = np.array([[2.0, 0.0, 685.0], [81.3, -79.3, 764.3], [-40.0, 25.0, 640.0]])


@pytest.fixture(scope="module")
def loaded():
    return tricept.Machine.from_yaml(CONFIG)


@pytest.mark.parametrize("kwargs,args", [
    (dict(Q=POINTS[1]), ["stiffness", *POINTS[1]]),
    (dict(cube=True, grid=4), ["stiffness", "--cube", "--grid", 4]),
], ids=["point", "cube"])
def test_stiffness_analysis_equals_the_cli(loaded, kwargs, args):
    assert_same_document(loaded.stiffness_analysis(**kwargs), run_cli(*args, "--config", CONFIG))


def test_vectorised_stiffness_equals_the_cli_point_by_point(loaded):
    r = loaded.stiffness(POINTS, threads=2)
    assert r.compliance.shape == (3, 3, 3) and r.deflection.shape == (3, 3)
    assert list(r.status) == [tricept.Status.ok] * 3
    for k, Q in enumerate(POINTS):
        doc = run_cli("stiffness", *Q, "--config", CONFIG)
        assert np.array_equal(r.compliance[k], np.array(doc["compliance"]))
        t = doc["translational_stiffness"]
        assert np.array_equal(r.translational_stiffness[k], [t["min"]["value"], t["mid"]["value"], t["max"]["value"]])
        assert np.array_equal(r.directions[k][:, 0], t["min"]["direction"])
        assert np.array_equal(r.rod_stiffness[k], doc["rod_stiffness"])
        assert np.array_equal(r.deflection[k], doc["deflection"])
        assert np.array_equal(r.rod_force[k], doc["rod_force"])
    one = loaded.stiffness(POINTS[0])
    assert one.status == tricept.Status.ok and one.compliance.shape == (3, 3)
    assert np.array_equal(one.compliance, r.compliance[0])


def test_stiffness_refusals(loaded):
    paper = tricept.Machine.paper()
    with pytest.raises(ValueError, match="has no stiffness section"):
        paper.stiffness(POINTS[0])
    with pytest.raises(ValueError, match="give either Q or cube=True"):
        loaded.stiffness_analysis(POINTS[0], cube=True)
    # A point out of stroke: its status, the values kept; one unreachable: zeros.
    r = loaded.stiffness([[0.0, 0.0, 2000.0], [0.0, 0.0, -5.0]])
    assert r.status[0] == tricept.Status.out_of_stroke and r.translational_stiffness[0, 0] > 0
    assert r.status[1] != tricept.Status.ok and not r.compliance[1].any()
