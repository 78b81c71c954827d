"""tricept: kinematics and positioning uncertainty (GUM) of Tricept-type parallel kinematic machines.

The same C++ library as the command line ``tricept-unc``, over numpy arrays::

    import numpy as np, tricept
    m = tricept.Machine.paper()                  # the paper's machine (data/tricept-paper.yaml)
    r = m.uncertainty(np.array([[2, 0, 685], [0, 50, 700]]), k=2)
    r.expanded_uncertainty                       # (2, 3), mm: U = k u of Qx, Qy, Qz
    m.sweep()["methods"]["direct"]["max"]        # the CLI's `sweep --json`, as a dict

Frames and units are the command line's (docs/cli.md): points Q [mm] in the fixed frame, the pose
(alpha, beta [rad], z [mm]), rod lengths [mm], covariances [mm^2]. Points are one array of shape
(3,) or an (N, 3) array; a point without a result has its status (`Status`) and zeros, never NaN.

The array functions (`ik`, `fk`, `sensitivity`, `covariance`, `uncertainty`) run on every core
without the GIL; the analyses (`point`, `sweep`, `cube`, `mc`, `budget`, `certify`,
`calibrate`) run the command line's own code and return its JSON document as a dict (numbers as
float, arrays of numbers as numpy arrays; the same keys and, to the bit, the same values). Ctrl-C
stops a long call with KeyboardInterrupt. Bad input raises ValueError, and what the machine cannot
do (an unreachable point, a cube that leaves the workspace) raises `KinematicsError`, both with
the command line's messages.
"""

from __future__ import annotations

import enum
import json
import math
import os
from dataclasses import dataclass
from typing import Any, Optional, Sequence

import numpy as np

from . import _tricept

__all__ = ["Machine", "Status", "KinematicsError", "IKResult", "FKResult", "UncertaintyResult",
           "__version__", "batch_architecture"]

__version__: str = _tricept.__version__
#: The instruction set of the batch kernels on this CPU ("fma3+avx2", "sse2", ...).
batch_architecture: str = _tricept.batch_architecture
KinematicsError = _tricept.KinematicsError
KinematicsError.__doc__ = "The machine cannot do what was asked: unreachable, out of stroke, singular, no forward solution."


class Status(enum.IntEnum):
    """What a kinematic or sensitivity computation found for one point (tricept::Status)."""
    ok = 0               #: a result, every rod within its stroke
    out_of_stroke = 1    #: a result, but a rod outside its stroke (see in_stroke)
    unreachable = 2      #: no pose reaches the point
    singular = 3         #: the pose is not determined
    ill_conditioned = 4  #: condition number of dQ/d(rods) above 1e6: refused
    not_converged = 5    #: forward kinematics: Newton did not converge (or another assembly mode)
    invalid_input = 6    #: a number that is not finite, or a length that is not positive
    cancelled = 7        #: stopped by a cancel request


assert [s.name for s in Status] == list(_tricept.status_names), "Status out of step with the C++ enum"


@dataclass(slots=True)
class IKResult:
    """Inverse kinematics of N points (or of one: the leading axis dropped)."""
    pose: np.ndarray       #: (N, 3): alpha [rad], beta [rad], z [mm]
    rods: np.ndarray       #: (N, 3): joint-to-joint lengths A0, A1, A-1 [mm]
    commanded: np.ndarray  #: (N, 3): the lengths to command [mm] (= rods without a rod calibration)
    in_stroke: np.ndarray  #: (N, 3) bool: each rod within [stroke_min, stroke_max]
    status: Any            #: (N,) int8 array of Status values (a Status for one point)


@dataclass(slots=True)
class FKResult:
    """Forward kinematics of N triples of commanded rod lengths (or of one)."""
    point: np.ndarray       #: (N, 3): end point Q [mm], fixed frame
    pose: np.ndarray        #: (N, 3): alpha [rad], beta [rad], z [mm]
    in_stroke: np.ndarray   #: (N, 3) bool
    status: Any             #: (N,) int8 array of Status values (a Status for one point)
    iterations: np.ndarray  #: (N,) Newton iterations


@dataclass(slots=True)
class UncertaintyResult:
    """The positioning uncertainty of N points (GUM, eqs. 20-21): U_y = A U_x A^T."""
    covariance: np.ndarray                #: (N, 3, 3): U_y [mm^2]
    standard_uncertainty: np.ndarray      #: (N, 3): u(Qx), u(Qy), u(Qz) = sqrt(diag U_y) [mm]
    expanded_uncertainty: np.ndarray      #: (N, 3): U = k u [mm]
    largest_standard_uncertainty: np.ndarray  #: (N,): sqrt(lambda_max(U_y)) [mm], the worst direction
    coverage_factor: float                #: k
    condition_number: np.ndarray          #: (N,): of dQ/d(rods) (0 where not computed)
    rods: np.ndarray                      #: (N, 3): joint-to-joint lengths [mm]
    in_stroke: np.ndarray                 #: (N, 3) bool
    status: Any                           #: (N,) int8 array of Status values (a Status for one point)
    route: str                            #: "closed form (eq. 20)" or "autodiff of the full model"


def _number(x: float) -> str:
    """A number for the command line, exactly (repr round-trips a double)."""
    v = float(x)
    return repr(v)


def _point_args(Q) -> list:
    q = np.asarray(Q, dtype=float).reshape(-1)
    if q.shape != (3,):
        raise ValueError(f"expected one point X, Y, Z [mm], got shape {np.shape(Q)}")
    return ["--"] + [_number(v) for v in q]


def _json_default(x):
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"{type(x).__name__} is not a config value")


class Machine:
    """A machine and its uncertain inputs: one config (docs/config.md), immutable.

    Build one with `Machine.paper()`, `Machine.from_yaml(path)` or `Machine.from_dict(d)`."""

    def __init__(self, core: "_tricept.Machine"):
        self._m = core

    # -- construction ------------------------------------------------------------------------
    @staticmethod
    def paper() -> "Machine":
        """The paper's machine (R = 330, r = 140 mm, stroke 568..858 mm) with its five inputs and cube."""
        return Machine(_tricept.Machine.paper())

    @staticmethod
    def from_yaml(path: str | os.PathLike) -> "Machine":
        """A config file (YAML, docs/config.md). ValueError names the file, line and key of a bad one."""
        return Machine(_tricept.Machine.from_yaml(os.fspath(path)))

    @staticmethod
    def from_dict(d: dict, source: str = "<dict>") -> "Machine":
        """A config given as a dict of the YAML schema (docs/config.md), e.g.
        ``{"machine": {"base_radius": 330, ...}, "inputs": {...}, "workspace": {"cube": {...}}}``.
        Numbers may be numpy scalars or arrays."""
        if not isinstance(d, dict):
            raise ValueError(f"from_dict: expected a dict, got {type(d).__name__}")
        return Machine(_tricept.Machine.from_text(json.dumps(d, default=_json_default), source))

    # -- description ---------------------------------------------------------------------------
    @property
    def source(self) -> str:
        """The config's file name, or '<built-in: data/tricept-paper.yaml>', or '<dict>'."""
        return self._m.source

    @property
    def geometry(self) -> dict:
        """The nominal machine [mm]: base_joints (3, 3) and platform_joints (3, 3) (row i: rod i's joint),
        tool, central_joint, rod_offset, rod_scale [mm/mm] (3,), stroke (min, max)."""
        return self._m.geometry

    @property
    def inputs(self) -> list:
        """The uncertain inputs' names, in the order of U_x (the paper's: A0, A1, A-1, r, R)."""
        return self._m.inputs

    @property
    def units(self) -> list:
        """Each input's unit: 'mm', '1' or 'K'."""
        return self._m.units

    @property
    def input_covariance(self) -> np.ndarray:
        """U_x (n, n) [unit_i unit_j] (eq. 22 for the paper's inputs)."""
        return self._m.input_covariance

    @property
    def input_model(self) -> str:
        """How Monte Carlo draws the inputs, in words."""
        return self._m.input_model

    @property
    def workspace_cube(self) -> Optional[tuple]:
        """The config's workspace cube as (centre (3,) [mm], side [mm]), or None."""
        return self._m.cube

    @property
    def closed_form(self) -> bool:
        """True when the paper's closed form (eq. 20) applies: its five inputs on joint angles 0, +-120 deg."""
        return self._m.closed_form

    def __repr__(self) -> str:
        return f"tricept.Machine({self.source!r}, {len(self.inputs)} inputs)"

    # -- arrays of points ------------------------------------------------------------------------
    def ik(self, Q, threads: int = 0) -> IKResult:
        """Inverse kinematics (section 2) of points Q [mm], shape (3,) or (N, 3), fixed frame.
        Equal to the command line's `ik` to the bit."""
        pose, rods, commanded, in_stroke, status, single = self._m._ik(Q, threads)
        return IKResult(pose, rods, commanded, in_stroke, Status(status) if single else status)

    def fk(self, rods, threads: int = 0) -> FKResult:
        """Forward kinematics (Newton, section 2) of commanded rod lengths A0, A1, A-1 [mm], shape (3,)
        or (N, 3). Equal to the command line's `fk` to the bit."""
        point, pose, in_stroke, status, iterations, single = self._m._fk(rods, threads)
        if single:
            return FKResult(point, pose, in_stroke, Status(status), iterations)
        return FKResult(point, pose, in_stroke, status, iterations)

    def sensitivity(self, Q, route: str = "auto", threads: int = 0) -> np.ndarray:
        """A = dQ/dx (eq. 20) at points Q: (N, 3, n) [mm per unit of each input] (or (3, n)); zeros
        where a point has no result (see `uncertainty(...).status`). `route`: "auto" (the closed form
        where it applies, else "autodiff"), "closed_form", or "autodiff" (the full model by
        automatic differentiation and the implicit function theorem: the command line's `point`)."""
        return self._m._uncertainty(Q, route, True, True, 1.0, threads)[8]

    def covariance(self, Q, route: str = "auto", check_condition: bool = True, threads: int = 0,
                   out: Optional[np.ndarray] = None) -> np.ndarray:
        """U_y = A U_x A^T (eq. 21) at points Q: (N, 3, 3) [mm^2] (or (3, 3)); zeros where a point has no
        result. `check_condition=False` (closed form only) skips the condition number: faster, and no
        pose is refused as ill-conditioned. `out`: an (N, 3, 3) float64 array to write into (no new
        memory: faster for repeated calls), returned."""
        return self._m._covariance(Q, route, check_condition, threads, out)

    def uncertainty(self, Q, k: float = 2.0, route: str = "auto", check_condition: bool = True,
                    threads: int = 0) -> UncertaintyResult:
        """Everything of the GUM at points Q: U_y, u, U = k u, sqrt(lambda_max), condition number, rods,
        statuses (see `covariance`)."""
        if not (0.0 < k < math.inf):
            raise ValueError(f"k: the coverage factor must be positive and finite, got {k}")
        U, u, expanded, largest, condition, rods, in_stroke, status, _, route_name, single = \
            self._m._uncertainty(Q, route, False, check_condition, float(k), threads)
        if single:
            return UncertaintyResult(U, u, expanded, largest, float(k), condition, rods, in_stroke, Status(status),
                                     route_name)
        return UncertaintyResult(U, u, expanded, largest, float(k), condition, rods, in_stroke, status, route_name)

    # -- the analyses: the command line's documents --------------------------------------------------
    def _run(self, args: Sequence[str]) -> dict:
        code, document = self._m._run(list(args))
        return document

    def point(self, Q, k: float = 2.0, probability: Optional[float] = None,
              ellipsoid_probability: float = 0.95) -> dict:
        """`tricept-unc point X Y Z --json`: A, U_y, u, U = k u (or k for a coverage `probability`),
        the coverage ellipsoid."""
        args = ["point", "--coverage-factor", _number(k), "--ellipsoid-probability", _number(ellipsoid_probability)]
        if probability is not None:
            args = ["point", "--coverage-probability", _number(probability),
                    "--ellipsoid-probability", _number(ellipsoid_probability)]
        return self._run(args + _point_args(Q))

    def sweep(self, method: str = "auto", grid: int = 48, samples: int = 16, threads: int = 0) -> dict:
        """`tricept-unc sweep --json`: the extrema of U_y over the config's cube along (alpha, beta)
        rays, by the paper's base-matrix method (eq. 24, "base"), directly ("direct"), or both."""
        return self._run(["sweep", "--method", str(method), "--grid", str(int(grid)), "--samples", str(int(samples)),
                          "--threads", str(int(threads))])

    def cube(self, check: bool = False) -> dict:
        """`tricept-unc cube --json`: the largest axis-aligned cube inside the stroke-limited workspace,
        or with `check`, whether the config's cube lies inside it (then status "out_of_stroke" when not)."""
        return self._run(["cube"] + (["--check"] if check else []))

    def mc(self, Q=None, trials: int = 0, seed: int = 1, probability: float = 0.95, digits: int = 2,
           threads: int = 0, cube: bool = False) -> dict:
        """`tricept-unc mc --json`: Monte Carlo (JCGM 101) through the exact forward kinematics at Q, or
        at the cube's corners, face centres and centre (`cube=True`), and the validation of the GUM
        result. `trials=0`: adaptive (JCGM 101 7.9). The same seed gives the same result for any threads."""
        args = ["mc", "--trials", str(int(trials)), "--seed", str(int(seed)), "--probability", _number(probability),
                "--digits", str(int(digits)), "--threads", str(int(threads))]
        if cube:
            if Q is not None:
                raise ValueError("mc: give either Q or cube=True, not both")
            return self._run(args + ["--cube"])
        if Q is None:
            raise ValueError("mc: give Q or cube=True")
        return self._run(args + _point_args(Q))

    def budget(self, Q=None, cube: bool = False, grid: int = 11) -> dict:
        """`tricept-unc budget --json`: each input's contribution and share of u^2 at Q, or with
        `cube=True` the range of each share over a grid^3 grid of the cube and where each dominates."""
        if cube:
            if Q is not None:
                raise ValueError("budget: give either Q or cube=True, not both")
            return self._run(["budget", "--cube", "--grid", str(int(grid))])
        if Q is None:
            raise ValueError("budget: give Q or cube=True")
        return self._run(["budget"] + _point_args(Q))

    def certify(self, tol: float = 1e-3, threads: int = 0) -> dict:
        """`tricept-unc certify --json`: certified bounds of U_y and sqrt(lambda_max) over the cube by
        interval branch and bound, each gap at most `tol` of its range (status "not_converged" when
        the box limit came first)."""
        return self._run(["certify", "--tol", _number(tol), "--threads", str(int(threads))])

    def calibrate(self, measurements: str | os.PathLike, params: str = "auto", prior: bool = False,
                  loss: str = "none", frame: str = "machine", instrument: Optional[str] = None,
                  out: Optional[str | os.PathLike] = None, tracker: Optional[str] = None,
                  tracker_range: Optional[str] = None, tracker_transverse: Optional[str] = None,
                  tracker_k: float = 2.0) -> dict:
        """`tricept-unc calibrate MEAS.csv --json`: identify the machine's deviations from tool-point
        measurements (CSV: A0,A1,A-1,x,y,z and sxx..szz, sx,sy,sz or sigma, id; docs/calibration.md).
        `tracker="X,Y,Z"` with `tracker_range="A,B"` and `tracker_transverse="C,D"` (MPEs, um and
        um/m) is a laser tracker's model for a file without uncertainty columns. With `out`, the
        calibrated config is written (atomically); load it with `Machine.from_yaml(out)`."""
        args = ["calibrate", os.fspath(measurements), "--params", params, "--loss", loss, "--frame", frame]
        if prior:
            args.append("--prior")
        if instrument is not None:
            args += ["--instrument", instrument]
        if tracker is not None:
            args += ["--tracker", tracker, "--tracker-k", _number(tracker_k)]
        if tracker_range is not None:
            args += ["--tracker-range", tracker_range]
        if tracker_transverse is not None:
            args += ["--tracker-transverse", tracker_transverse]
        if out is not None:
            args += ["--out", os.fspath(out)]
        return self._run(args)
