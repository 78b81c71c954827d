"""tricept: kinematics and positioning uncertainty (GUM) of Tricept-type parallel kinematic machines.

The same C++ library as the command line ``tricept-unc``, over numpy arrays::

    import numpy as np, tricept
    m = tricept.Machine.paper()                  # the paper's machine (data/tricept-paper.yaml)
    r = m.uncertainty(np.array([[2, 0, 685], [0, 50, 700]]), k=2)
    r.expanded_uncertainty                       # (2, 3), mm: U = k u of Qx, Qy, Qz
    m.sweep().methods.direct.max                 # the CLI's `sweep --json`, as attributes

Frames and units are the command line's (docs/cli.md): points Q [mm] in the fixed frame, the pose
(alpha, beta [rad], z [mm]), rod lengths [mm], covariances [mm^2]. Points are one array of shape
(3,) or an (N, 3) array; a point without a pose has its status (`Status`) and zeros, an out-of-stroke point its
extrapolated values and the status out_of_stroke; `nan_for_failed=True` gives NaN where the status is not ok.

The array functions (`ik`, `fk`, `sensitivity`, `covariance`, `uncertainty`) run on every core
without the GIL; the analyses (`point`, `sweep`, `cube`, `mc`, `budget`, `certify`,
`calibrate`, `plan`, `report`, and the module's `design`) call the application layer that the
command line calls (no command line in between) and return its result (a `Result`: the JSON
document's fields as attributes and as a mapping, numbers as float, arrays of numbers as numpy
arrays; the same keys and, to the bit, the same values; the exit code and the verdict). Ctrl-C
stops a long call with KeyboardInterrupt. Bad input raises ValueError, and what the machine cannot
do (an unreachable point, a cube that leaves the workspace) raises `KinematicsError`, both with
the command line's messages, naming the method's arguments where those name a flag.
"""

from __future__ import annotations

import contextvars
import enum
import functools
import io
import json
import math
import os
import re
import warnings as _warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Optional, Sequence

import numpy as np
from numpy.typing import ArrayLike

from . import _tricept

__all__ = ["Machine", "design", "compensate", "validate", "Status", "KinematicsError", "TriceptWarning", "Cancel", "Cancelled",
           "IKResult", "FKResult", "Result", "PointResult", "SweepResult", "CubeResult", "McResult", "BudgetResult",
           "CertifyResult", "CalibrationResult", "PlanResult", "Iso9283Result", "Iso230Result", "Iso230_4Result", "MapsResult", "DesignResult",
           "CompensationResult", "ValidationResult",
           "UncertaintyResult", "PathResult", "StiffnessArrays", "StiffnessResult", "History", "HistoryTrend", "__version__", "batch_architecture"]

__version__: str = _tricept.__version__
#: The instruction set of the batch kernels on this CPU ("fma3+avx2", "sse2", ...).
batch_architecture: str = _tricept.batch_architecture
KinematicsError = _tricept.KinematicsError
#: A cancellation token: `t = tricept.Cancel()`; `m.sweep(cancel=t)` on one thread, `t.set()` on
#: another stops that analysis soon after with `tricept.Cancelled` (Ctrl-C stops only the call of
#: Python's main thread, with KeyboardInterrupt).
Cancel = _tricept.Cancel
Cancelled = _tricept.Cancelled
Cancelled.__doc__ = "An analysis stopped by its tricept.Cancel."
KinematicsError.__doc__ = "The machine cannot do what was asked: unreachable, out of stroke, singular, no forward solution."


class TriceptWarning(UserWarning):
    """What the command line prints on stderr as "tricept-unc: ..." beside a result: a check that
    failed without stopping the analysis (a calibration's chi-square, a toolpath's long moves, an
    understated uncertainty). `warnings.simplefilter("error", tricept.TriceptWarning)` makes them
    exceptions."""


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
    behind_base = 8      #: only the platform flipped through the base reaches the point: refused
    joint_limit = 9      #: a result, but a joint tilts beyond machine.joint_limits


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
    route: str                            #: "closed form (eq. 20)", "full model (SIMD)" or "autodiff of the full model"


@dataclass(slots=True)
class StiffnessArrays:
    """The stiffness of the machine at N points (docs/stiffness.md): the virtual-joint springs of
    the config's `stiffness` section, linear at each commanded pose. Zeros where a point has no
    pose or a singular stiffness (`status`); an out-of-stroke point keeps its values."""
    compliance: np.ndarray               #: (N, 3, 3): C [mm/N], a force at the tool point, the platform free to turn
    translational_stiffness: np.ndarray  #: (N, 3): C^-1's eigenvalues [N/um], ascending: [:, 0] the smallest
    directions: np.ndarray               #: (N, 3, 3): column j the direction of translational_stiffness[:, j] (unit, fixed frame)
    rod_stiffness: np.ndarray            #: (N, 3): each rod's drive in series with its tube [N/um]
    deflection: Optional[np.ndarray]     #: (N, 3): the tool point's deflection under the config's loads [mm]; None without loads
    rod_force: Optional[np.ndarray]      #: (N, 3): the rods' forces under the loads [N], tension positive; None without loads
    status: Any                          #: (N,) int8 array of Status values (a Status for one point)


def _point(Q) -> np.ndarray:
    q = np.asarray(Q, dtype=float).reshape(-1)
    if q.shape != (3,):
        raise ValueError(f"expected one point X, Y, Z [mm], got shape {np.shape(Q)}")
    return q


def _points(Q, name: str, what: str):
    """Q as float64 (the same object when it already is a float64 array: no copy), or a TypeError
    that names the argument and the shape expected (pybind11's "incompatible function arguments"
    names neither)."""
    if isinstance(Q, np.ndarray) and Q.dtype == np.float64:
        return Q
    if isinstance(Q, (str, bytes)):
        raise TypeError(f"{name}: expected {what} as numbers, an array of shape (3,) or (N, 3), got the string {Q!r}")
    try:
        return np.asarray(Q, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name}: expected {what} as numbers, an array of shape (3,) or (N, 3), got {type(Q).__name__} ({e})") from None


def _numbers(value, n: int, name: str, what: str):
    """An option's n numbers (a tuple, list or array; "a,b,c" text is read too), or None for None:
    what the options' typed fields take (app/option_text.hpp). A TypeError names the argument."""
    if value is None:
        return None
    if isinstance(value, (str, bytes)):
        value = value.decode() if isinstance(value, bytes) else value
        try:
            value = [float(v) for v in value.split(",")]
        except ValueError:
            raise TypeError(f"{name}: expected {what}, {n} numbers, got {value!r}") from None
    try:
        v = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected {what}, {n} numbers, got {type(value).__name__}") from None
    if v.shape != (n,):
        raise TypeError(f"{name}: expected {what}, {n} numbers, got {v.size}")
    return v


def _named_numbers(value, name: str):
    """An option's KEY=VALUE list as (key, number) pairs: a dict ({"rods": 0.004}), pairs, or the
    command line's text ("rods=0.004,r=0.01"); None for none."""
    if value is None:
        return []
    if isinstance(value, str):
        items = []
        for item in filter(None, value.split(",")):
            key, eq, v = item.partition("=")
            if not eq or not key or not v:
                raise TypeError(f"{name}: {item!r} is not KEY=VALUE")
            items.append((key, v))
        value = items
    elif isinstance(value, dict):
        value = list(value.items())
    try:
        return [(str(k), float(v)) for k, v in value]
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a dict of numbers, or pairs (name, number), got {value!r}") from None


def _tracker(tracker, tracker_range, tracker_transverse, tracker_k):
    return _options(_tricept.TrackerOptions, station=_numbers(tracker, 3, "tracker", "the station X, Y, Z [mm]"),
                    range=_numbers(tracker_range, 2, "tracker_range", "the MPE A, B [um, um/m]"),
                    transverse=_numbers(tracker_transverse, 2, "tracker_transverse", "the MPE C, D [um, um/m]"),
                    k=float(tracker_k))


def _measurement_table(commanded, measured, sigma, covariance, temperature):
    """The measurements as arrays, as a measurement file's columns (names, an (N, C) array):
    `commanded` (N, 3) A0, A1, A-1 and `measured` (N, 3) x, y, z [the points' unit]; `covariance`
    (N, 3, 3) or `sigma` (N, 3), (N,) or one number [the points' unit], or neither (the instrument's
    or the tracker's model then); `temperature` (N,) [degC], a dict of them one an element
    ({"rods": ..., "base": ...}: the config's thermal.rods, thermal.base; columns T_rods, T_base),
    or None."""
    c = np.asarray(commanded, dtype=np.float64)
    y = np.asarray(measured, dtype=np.float64)
    if c.ndim != 2 or c.shape[1] != 3:
        raise TypeError(f"commanded: expected the rod lengths A0, A1, A-1 as an array of shape (N, 3), got shape {c.shape}")
    if y.shape != c.shape:
        raise TypeError(f"measured: expected the points x, y, z as an array of shape {c.shape} (as commanded), got shape {y.shape}")
    n = len(c)
    names, columns = ["A0", "A1", "A-1", "x", "y", "z"], [c, y]
    if covariance is not None and sigma is not None:
        raise TypeError("give sigma or covariance, not both")
    if covariance is not None:
        s = np.asarray(covariance, dtype=np.float64)
        if s.shape != (n, 3, 3):
            raise TypeError(f"covariance: expected an array of shape ({n}, 3, 3), got shape {s.shape}")
        names += ["sxx", "sxy", "sxz", "syy", "syz", "szz"]
        columns.append(s[:, [0, 0, 0, 1, 1, 2], [0, 1, 2, 1, 2, 2]])
    elif sigma is not None:
        s = np.asarray(sigma, dtype=np.float64)
        if s.ndim == 0 or s.shape == (n,):
            names.append("sigma")
            columns.append(np.broadcast_to(s, (n,)).reshape(n, 1))
        elif s.shape == (n, 3):
            names += ["sx", "sy", "sz"]
            columns.append(s)
        else:
            raise TypeError(f"sigma: expected one number or an array of shape ({n},) or ({n}, 3), got shape {s.shape}")
    if isinstance(temperature, dict):
        if not temperature:
            raise TypeError("temperature: an empty dict (give one array a thermal input: {'rods': ..., 'base': ...})")
        for element, values in temperature.items():
            t = np.asarray(values, dtype=np.float64)
            if t.shape != (n,):
                raise TypeError(f"temperature[{element!r}]: expected an array of shape ({n},) [degC], got shape {t.shape}")
            names.append("T_" + str(element).removeprefix("thermal."))
            columns.append(t.reshape(n, 1))
    elif temperature is not None:
        t = np.asarray(temperature, dtype=np.float64)
        if t.shape != (n,):
            raise TypeError(f"temperature: expected an array of shape ({n},) [degC], got shape {t.shape}")
        names.append("T")
        columns.append(t.reshape(n, 1))
    return names, np.ascontiguousarray(np.hstack(columns))


def _set_measurements(o, commanded, measured, sigma, covariance, temperature):
    if commanded is None and measured is None:
        if sigma is not None or covariance is not None or temperature is not None:
            raise TypeError("sigma, covariance and temperature go with commanded= and measured=")
        return
    if commanded is None or measured is None:
        raise TypeError("give both commanded= and measured= (arrays of shape (N, 3))")
    o._set_table(*_measurement_table(commanded, measured, sigma, covariance, temperature))


def _nan_where_failed(values, status):
    """A float copy of `values` (leading axis: the points, or none for one point) with NaN at every
    point whose status is not ok."""
    v = np.array(values, dtype=np.float64, copy=True)
    bad = np.asarray(status) != int(Status.ok)
    if v.ndim == 0 or np.ndim(status) == 0:
        return np.full_like(v, np.nan) if bool(bad) else v
    v[bad] = np.nan
    return v


def _options(cls, _extra=None, **fields):
    """The application layer's options (app/analyses.hpp) from keyword arguments: each field by
    its C++ name (the class's `_fields`, from app/option_fields.hpp). `_extra` holds the keyword
    arguments a method takes as `**options`: any field of the class by its name, so that an
    option declared in C++ is usable from Python without an edit here. A name that is no field,
    or one the method sets from an argument of its own, is a TypeError; a value of the wrong type
    fails with pybind11's TypeError."""
    o = cls()
    for name, value in fields.items():
        setattr(o, name, value)
    names = {f[0] for f in cls._fields}
    for name, value in (_extra or {}).items():
        if name not in names:
            raise TypeError(f"unexpected keyword argument {name!r} (the options: {', '.join(sorted(names))})")
        if name in fields:
            raise TypeError(f"{name!r} is set by the method's own argument")
        setattr(o, name, os.fspath(value) if isinstance(value, os.PathLike) else value)
    return o


def _warn(messages, stacklevel: int = 3):
    naming = _naming.get()
    for m in messages:
        _warnings.warn(m if naming is None else _python_message(m, *naming), TriceptWarning, stacklevel=stacklevel + 1)


# -- the analyses' results ---------------------------------------------------------------------
# Each analysis returns its typed result (app/NAME.hpp) as the command line's --json renders it:
# one declaration of the fields (C++'s to_json), read here as attributes. `r.covariance` and
# `r["covariance"]` are the same value; nested objects are records with attributes too.

def _wrap(value):
    if isinstance(value, dict):
        return _Record(value)
    if isinstance(value, list):
        return [_wrap(v) for v in value]
    return value


def _plain(value):
    if isinstance(value, _Record):
        return {k: _plain(v) for k, v in value._d.items()}
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.copy()
    return value


class _Record(Mapping):
    """A JSON object of a result: its keys as attributes (and as a read-only mapping)."""
    __slots__ = ("_d",)

    def __init__(self, d: dict):
        object.__setattr__(self, "_d", d)

    def __getattr__(self, name: str):
        try:
            return _wrap(self._d[name])
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no field {name!r} (its fields: {', '.join(self._d)})") from None

    def __setattr__(self, name, value):
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __getitem__(self, key):
        return _wrap(self._d[key])

    def __iter__(self):
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)

    def __dir__(self):
        return sorted(set(super().__dir__()) | {k for k in self._d if k.isidentifier()})

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(self._d)})"

    def to_dict(self) -> dict:
        """The fields as plain dicts and lists (numpy arrays copied): json.dumps-able with a
        default for arrays, the command line's --json document."""
        return _plain(self)


class Result(_Record):
    """An analysis' result: the fields of its document (the command line's --json) as attributes,
    and what the command line would have exited with.

    `exit_code`: the command line's (docs/cli.md, "Exit codes"): 0, or 3 for a failed judgement
    that the command line reports by its code (a specification exceeded, an understated
    uncertainty, a fit refused for `out`). `passed`: the analysis' verdict where it judged
    something (False whenever the exit code is 3; a calibration that fails its checks is False
    whether written or not), None where it did not; `verdict`: "passed", "FAILED" or None.
    `warnings`: what the command line prints on stderr (also issued as TriceptWarning)."""
    __slots__ = ("exit_code", "warnings")

    def __init__(self, document: dict, exit_code: int = 0, warnings: Sequence[str] = ()):
        super().__init__(document)
        object.__setattr__(self, "exit_code", int(exit_code))
        object.__setattr__(self, "warnings", tuple(warnings))

    def _judgement(self) -> Optional[bool]:
        """The analysis' own verdict in its document, None where it judged nothing."""
        return None

    @property
    def passed(self) -> Optional[bool]:
        return False if self.exit_code == 3 else self._judgement()

    @property
    def verdict(self) -> Optional[str]:
        p = self.passed
        return None if p is None else "passed" if p else "FAILED"

    def __repr__(self) -> str:
        v = self.verdict
        return f"{type(self).__name__}({', '.join(self._d)}{'' if v is None else '; ' + v})"


class PointResult(Result):
    """`Machine.point`: `pose`, `rods`, `sensitivity` (A, eq. 20), `input_covariance` (U_x),
    `covariance` (U_y, eq. 21) [mm^2], `standard_uncertainty`, `expanded_uncertainty` [mm],
    `coverage_factor`, `largest_standard_uncertainty` [mm], `coverage_ellipsoid`."""


class SweepResult(Result):
    """`Machine.sweep`: `methods` (each: `max`, `min`, the extreme points and rays of U_y, eq. 24),
    `worst`, and with `spec_um` the `spec` judged (`passed`)."""

    def _judgement(self) -> Optional[bool]:
        return self._d["spec"]["passed"] if "spec" in self._d else None


class CubeResult(Result):
    """`Machine.cube`: the largest inscribed cube (`cube`: `center`, `side`), or with `check` the
    config's cube judged against the workspace (`inside_workspace`, `margin` [mm])."""

    def _judgement(self) -> Optional[bool]:
        return self._d["inside_workspace"] if self._d.get("mode") == "check" else None


class McResult(Result):
    """`Machine.mc`: Monte Carlo (JCGM 101): `mean`, `covariance`, `coverage_interval`,
    `validation` of the GUM result per coordinate (or `points`, with `cube=True`)."""


class StiffnessResult(Result):
    """`Machine.stiffness_analysis`: the stiffness at a point (`stiffness_tool`, `compliance`,
    `translational_stiffness`, `deflection` under the loads and `deflection_standard_uncertainty`,
    `inputs`), or over the cube (`min_translational_stiffness`, `largest_deflection`)."""


class BudgetResult(Result):
    """`Machine.budget`: each input's share of the variance of Qx, Qy, Qz (`rows`), at a point or
    over the cube."""


class CertifyResult(Result):
    """`Machine.certify`: proved bounds of U_y over the cube; with `spec_um`, `spec.verdict`
    (pass, fail or undecided: `passed` is None when undecided)."""

    def _judgement(self) -> Optional[bool]:
        return {"pass": True, "fail": False}.get(self._d.get("spec", {}).get("verdict"))


class CalibrationResult(Result):
    """`Machine.calibrate`: the identified `parameters` with their covariance, the fit's statistics
    (`fit`: chi-square, s0^2, RMS residual), the `checks` (`passed`: FAILED when a check fails,
    written or not), and with `holdout` the held-out validation."""

    def _judgement(self) -> Optional[bool]:
        return self._d["checks"]["passed"] if "checks" in self._d else None


class PlanResult(Result):
    """`Machine.plan`: the chosen poses and their design criterion against random plans."""


class Iso9283Result(Result):
    """`Machine.iso9283`: predicted (and measured) AP, RP, AD, RD at the test poses; with
    `spec_ap_um`/`spec_rp_um` and measured cycles, the `acceptance` judged."""

    def _judgement(self) -> Optional[bool]:
        return self._d["acceptance"]["passed"] if "acceptance" in self._d else None


class Iso230Result(Result):
    """`Machine.iso230_2`: predicted (and measured) E, M, R, A, B along the test line."""


class Iso230_4Result(Result):
    """`Machine.iso230_4`: the circular test's G, G(b), H, F predicted (with the mean trace and its
    band, `trace`), or measured; with `spec_g_um`/`spec_gb_um` the `acceptance` judged."""

    def _judgement(self) -> Optional[bool]:
        return self._d["acceptance"]["passed"] if "acceptance" in self._d else None


class MapsResult(Result):
    """`Machine.maps`: the files written (`files`) and the faces' extremes."""


class DesignResult(Result):
    """`tricept.design`: the Pareto front (front.json's document)."""


class CompensationResult(Result):
    """`tricept.compensate`: the corrected program's or the table's summary."""


class ValidationResult(Result):
    """`tricept.validate`: `validation` (mean squared Mahalanobis distance against 3, its standard
    error, the share inside the 95 % ellipsoid, `verdict`: holds, conservative or understated;
    `passed` is False when understated)."""

    def _judgement(self) -> Optional[bool]:
        return self._d["validation"]["verdict"] != "understated" if "validation" in self._d else None


def _result(cls, result, stacklevel: int = 4):
    code, document, warnings = result
    _warn(warnings, stacklevel=stacklevel)
    return cls(document, code, warnings)


# The flags of a composite option that the field lists do not name (its parts' own flags).
_COMPOSITE_FLAGS = {"--tracker-range": "tracker_range", "--tracker-transverse": "tracker_transverse", "--tracker-k": "tracker_k"}


def _python_message(message: str, cls, renamed=None) -> str:
    """The analysis' message with the command line's flags (`--grid`) as the Python arguments
    that set them (`grid`; `renamed` maps a field to the argument of another name: {"coverage_factor": "k"})."""
    names = dict(_COMPOSITE_FLAGS)
    defaults = cls()
    booleans = {f for f, _ in cls._fields if isinstance(getattr(defaults, f, None), bool)}
    for field, flags in cls._fields:
        for flag in flags.split(","):
            if flag.startswith("--"):
                name = (renamed or {}).get(field, field)
                names[flag] = f"{name}=True" if field in booleans and name == field else name
    # A flag with its metavariable ("--step MM", "--tracker-range A,B"): the argument's name alone.
    return re.sub(r"(?<![\w-])(--[a-z][a-z0-9-]*)( [A-Z][A-Z0-9_]*(,[A-Z][A-Z0-9_]*)*\b)?",
                  lambda m: names[m.group(1)] if m.group(1) in names else m.group(0), message)


_naming = contextvars.ContextVar("_naming", default=None)


def _analysis(options_class, **renamed):
    """A method that runs an analysis with `options_class`: its ValueErrors and warnings name the
    method's arguments, not the command line's flags (_python_message; `renamed`: the fields the
    method sets from an argument of another name, field="argument")."""
    def decorate(fn):
        @functools.wraps(fn)
        def run(*args, **kwargs):
            token = _naming.set((options_class, renamed))
            try:
                return fn(*args, **kwargs)
            except ValueError as e:
                raise ValueError(_python_message(str(e), options_class, renamed)) from None
            finally:
                _naming.reset(token)
        return run
    return decorate


def _json_default(x):
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"{type(x).__name__} is not a config value")


@dataclass
class PathResult:
    """`Machine.path`'s result: the command line's summary document, and the rows (a numpy
    structured array of its CSV columns) when they were not written to a file."""
    summary: dict
    rows: Optional[np.ndarray]

    def to_dict(self) -> dict:
        return {"summary": self.summary, "rows": None if self.rows is None else {n: self.rows[n] for n in self.rows.dtype.names}}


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
        pose, rods, commanded, in_stroke, status, single = self._m._ik(_points(Q, "Q", "points X, Y, Z [mm]"), threads)
        return IKResult(pose, rods, commanded, in_stroke, Status(status) if single else status)

    def fk(self, rods, threads: int = 0) -> FKResult:
        """Forward kinematics (Newton, section 2) of commanded rod lengths A0, A1, A-1 [mm], shape (3,)
        or (N, 3). Equal to the command line's `fk` to the bit. `in_stroke` is each length's stroke
        verdict, also where no pose was found (a length out of stroke then says why)."""
        point, pose, in_stroke, status, iterations, single = self._m._fk(_points(rods, "rods", "rod lengths A0, A1, A-1 [mm]"), threads)
        if single:
            return FKResult(point, pose, in_stroke, Status(status), iterations)
        return FKResult(point, pose, in_stroke, status, iterations)

    def sensitivity(self, Q, route: str = "auto", threads: int = 0, nan_for_failed: bool = False) -> np.ndarray:
        """A = dQ/dx (eq. 20) at points Q: (N, 3, n) [mm per unit of each input] (or (3, n)); zeros
        where a point has no pose, the extrapolated values where it is out of stroke (see
        `uncertainty(...).status`); `nan_for_failed=True`: NaN wherever the status is not ok.
        `route`: "auto" (the closed form where it applies, else "full"), "closed_form", "full"
        (the full model's SIMD kernel, its derivatives written out: "autodiff"'s numbers to
        1e-12) or "autodiff" (the full model by automatic differentiation and the implicit
        function theorem, point by point: the command line's `point` to the bit)."""
        r = self._m._uncertainty(_points(Q, "Q", "points X, Y, Z [mm]"), route, True, True, 1.0, threads)
        return _nan_where_failed(r[8], r[7]) if nan_for_failed else r[8]

    def covariance(self, Q, route: str = "auto", check_condition: bool = True, threads: int = 0,
                   out: Optional[np.ndarray] = None, nan_for_failed: bool = False) -> np.ndarray:
        """U_y = A U_x A^T (eq. 21) at points Q: (N, 3, 3) [mm^2] (or (3, 3)); zeros where a point has no
        pose, the extrapolated U_y where it is out of stroke; `nan_for_failed=True`: NaN wherever
        the status is not ok (computed with the statuses, as `uncertainty`). `check_condition=False`
        (closed form only) skips the condition number: faster, and no pose is refused as
        ill-conditioned. `out`: an (N, 3, 3) float64 array to write into (no new memory: faster for
        repeated calls), returned."""
        Q = _points(Q, "Q", "points X, Y, Z [mm]")
        if not nan_for_failed:
            return self._m._covariance(Q, route, check_condition, threads, out)
        r = self._m._uncertainty(Q, route, False, check_condition, 1.0, threads)
        U = _nan_where_failed(r[0], r[7])
        if out is not None:
            out[...] = U
            return out
        return U

    def uncertainty(self, Q, k: float = 2.0, route: str = "auto", check_condition: bool = True,
                    threads: int = 0, nan_for_failed: bool = False) -> UncertaintyResult:
        """Everything of the GUM at points Q: U_y, u, U = k u, sqrt(lambda_max), condition number, rods,
        statuses (see `covariance`). A point without a pose has zeros; an out-of-stroke one keeps
        its values (the model extrapolated beyond the stroke: `in_stroke` says which rod) and its
        status `out_of_stroke`. `nan_for_failed=True` puts NaN in the uncertainty fields (not the
        rods) of every point whose status is not ok."""
        if not (0.0 < k < math.inf):
            raise ValueError(f"k: the coverage factor must be positive and finite, got {k}")
        U, u, expanded, largest, condition, rods, in_stroke, status, _, route_name, single = \
            self._m._uncertainty(_points(Q, "Q", "points X, Y, Z [mm]"), route, False, check_condition, float(k), threads)
        if nan_for_failed:
            U, u, expanded, largest, condition = (_nan_where_failed(a, status) for a in (U, u, expanded, largest, condition))
        if single:
            return UncertaintyResult(U, u, expanded, largest, float(k), condition, rods, in_stroke, Status(status),
                                     route_name)
        return UncertaintyResult(U, u, expanded, largest, float(k), condition, rods, in_stroke, status, route_name)

    # -- the analyses: the application layer's documents (the command line's --json) --------------
    @_analysis(_tricept.PointOptions, coverage_factor="k", coverage_probability="probability")
    def point(self, Q: ArrayLike, k: float = 2.0, probability: Optional[float] = None,
              ellipsoid_probability: float = 0.95, **options) -> PointResult:
        """`tricept-unc point X Y Z --json`: A, U_y, u, U = k u (or k for a coverage `probability`),
        the coverage ellipsoid."""
        o = _options(_tricept.PointOptions, options, point=_point(Q), coverage_factor=float(k),
                     ellipsoid_probability=float(ellipsoid_probability))
        if probability is not None:
            o.coverage_probability = float(probability)
        return _result(PointResult, self._m._point(o))

    @_analysis(_tricept.SweepOptions)
    def sweep(self, method: str = "auto", grid: int = 48, samples: int = 16, threads: int = 0,
              coverage_factor: float = 2.0, spec_um: float = 0.0, **options) -> SweepResult:
        """`tricept-unc sweep --json`: the extrema of U_y over the config's cube along (alpha, beta)
        rays, by the paper's base-matrix method (eq. 24, "base"), directly ("direct"), or both.
        `spec_um > 0`: the document's `spec` holds the verdict on U = k sqrt(lambda_max) <= spec_um
        at the cube's worst point (`passed`)."""
        return _result(SweepResult, self._m._sweep(_options(_tricept.SweepOptions, options, method=str(method), grid=int(grid),
                                                 samples=int(samples), threads=int(threads),
                                                 coverage_factor=float(coverage_factor), spec_um=float(spec_um))))

    @_analysis(_tricept.CubeOptions, certify_tolerance="certify_tol")
    def cube(self, check: bool = False, certify: bool = False, certify_tol: float = 0.01, threads: int = 0, **options) -> CubeResult:
        """`tricept-unc cube --json`: the largest axis-aligned cube inside the stroke-limited workspace
        (with `certify`, a proven upper bound on its side), or with `check`, whether the config's
        cube lies inside it (then status "out_of_stroke" when not)."""
        return _result(CubeResult, self._m._cube(_options(_tricept.CubeOptions, options, check=bool(check), certify=bool(certify),
                                                certify_tolerance=float(certify_tol), threads=int(threads))))

    @_analysis(_tricept.McOptions)
    def mc(self, Q: Optional[ArrayLike] = None, trials: int = 0, seed: int = 1, probability: float = 0.95, digits: int = 2,
           threads: int = 0, cube: bool = False, **options) -> McResult:
        """`tricept-unc mc --json`: Monte Carlo (JCGM 101) through the exact forward kinematics at Q, or
        at the cube's corners, face centres and centre (`cube=True`), and the validation of the GUM
        result. `trials=0`: adaptive (JCGM 101 7.9). The same seed gives the same result for any threads."""
        if cube and Q is not None:
            raise ValueError("mc: give either Q or cube=True, not both")
        if not cube and Q is None:
            raise ValueError("mc: give Q or cube=True")
        o = _options(_tricept.McOptions, options, cube=bool(cube), trials=int(trials), seed=int(seed),
                     probability=float(probability), digits=int(digits), threads=int(threads))
        if Q is not None:
            o.point = _point(Q)
        return _result(McResult, self._m._mc(o))

    @_analysis(_tricept.BudgetOptions)
    def budget(self, Q: Optional[ArrayLike] = None, cube: bool = False, grid: int = 11, tighten: Optional[dict | str] = None, **options) -> BudgetResult:
        """`tricept-unc budget --json`: each input's contribution and share of u^2 at Q, or with
        `cube=True` the range of each share over a grid^3 grid of the cube and where each dominates.
        `tighten={"rods": 0.004, ...}` (or "rods=0.004,..."): what if these inputs had these
        tolerances [mm]: the budget of the changed machine and `what_if`, its worst case before
        and after (at Q, or the sweep's over the cube); this Machine is unchanged."""
        if cube and Q is not None:
            raise ValueError("budget: give either Q or cube=True, not both")
        if not cube and Q is None:
            raise ValueError("budget: give Q or cube=True")
        if isinstance(tighten, dict):
            tighten = ",".join(f"{k}={float(v)!r}" for k, v in tighten.items())
        o = _options(_tricept.BudgetOptions, options, cube=bool(cube), grid=int(grid), tighten=_named_numbers(tighten, "tighten"))
        if Q is not None:
            o.point = _point(Q)
        return _result(BudgetResult, self._m._budget(o))

    def stiffness(self, Q, threads: int = 0) -> StiffnessArrays:
        """The stiffness at points Q [mm], shape (3,) or (N, 3): the tool point's compliance, the
        smallest and largest translational stiffness and their directions, the rods' stiffness,
        and under the config's loads the deflection and the rods' forces (docs/stiffness.md).
        The same numbers as `stiffness X Y Z --json` of the command line, to the bit."""
        c, values, directions, rods, deflection, force, status, single = \
            self._m._stiffness(_points(Q, "Q", "points X, Y, Z [mm]"), threads)
        return StiffnessArrays(c, values, directions, rods, deflection, force, Status(status) if single else status)

    @_analysis(_tricept.StiffnessOptions)
    def stiffness_analysis(self, Q: Optional[ArrayLike] = None, cube: bool = False, grid: int = 9, threads: int = 0,
                           **options) -> StiffnessResult:
        """`tricept-unc stiffness --json`: at Q, the 6x6 stiffness at the tool point, the compliance,
        the translational stiffness, and under the config's loads the deflection with its standard
        uncertainty from the springs' and loads' tolerances and each one's share; with `cube=True`,
        the smallest translational stiffness and the largest deflection over the config's cube."""
        if cube and Q is not None:
            raise ValueError("stiffness_analysis: give either Q or cube=True, not both")
        if not cube and Q is None:
            raise ValueError("stiffness_analysis: give Q or cube=True")
        o = _options(_tricept.StiffnessOptions, options, cube=bool(cube), grid=int(grid), threads=int(threads))
        if Q is not None:
            o.point = _point(Q)
        return _result(StiffnessResult, self._m._stiffness_analysis(o))

    @_analysis(_tricept.CertifyOptions, tolerance="tol")
    def certify(self, tol: float = 1e-3, threads: int = 0, coverage_factor: float = 2.0, spec_um: float = 0.0, **options) -> CertifyResult:
        """`tricept-unc certify --json`: certified bounds of U_y and sqrt(lambda_max) over the cube by
        interval branch and bound, each gap at most `tol` of its range (status "not_converged" when
        the box limit came first), and U = k sqrt(lambda_max) (`expanded_uncertainty_um`).
        `spec_um > 0`: the proved verdict in `spec.verdict`: "pass", "fail" or "undecided"."""
        return _result(CertifyResult, self._m._certify(_options(_tricept.CertifyOptions, options, tolerance=float(tol), threads=int(threads),
                                                   coverage_factor=float(coverage_factor), spec_um=float(spec_um))))

    @_analysis(_tricept.CalibrateOptions, rank_tolerance="rank_tol", min_singular_value="min_sv")
    def calibrate(self, measurements: Optional[str | os.PathLike] = None, params: str = "auto", prior: bool = False,
                  loss: str = "none", frame: str = "machine", instrument: Optional[ArrayLike] = None,
                  out: Optional[str | os.PathLike] = None, tracker: Optional[ArrayLike] = None,
                  tracker_range: Optional[ArrayLike] = None, tracker_transverse: Optional[ArrayLike] = None,
                  tracker_k: float = 2.0, poses: Optional[str | os.PathLike] = None,
                  points: Optional[str | os.PathLike] = None, points_unit: str = "mm",
                  reference_temperature: float = 20.0, rank_tol: float = 1e-6, min_sv: float = 1.0,
                  force: bool = False, holdout: float = 0.0, commanded: Optional[ArrayLike] = None,
                  measured: Optional[ArrayLike] = None, sigma: Optional[ArrayLike] = None,
                  covariance: Optional[ArrayLike] = None, temperature: Optional[ArrayLike] = None, **options) -> CalibrationResult:
        """`tricept-unc calibrate MEAS.csv --json`: identify the machine's deviations from tool-point
        measurements (CSV: A0,A1,A-1,x,y,z and sxx..szz, sx,sy,sz or sigma, id; docs/calibration.md),
        or from the controller's `poses` and the instrument's `points` joined on their ids, or
        from arrays: `commanded` (N, 3) rod lengths and `measured` (N, 3) points, with `sigma`
        ((N, 3), (N,) or one number) or `covariance` (N, 3, 3) in the points' unit, and
        `temperature` (N,) [degC].
        `tracker=(X, Y, Z)` with `tracker_range=(A, B)` and `tracker_transverse=(C, D)` (MPEs, um and
        um/m) is a laser tracker's model for a file without uncertainty columns. With `out`, the
        calibrated config is written (atomically); load it with `Machine.from_yaml(out)`. A fit
        that fails its checks (the document's `checks`: chi-square, a deviation beyond 5 prior
        standard uncertainties, temperatures outside the config's range) is not written: ValueError
        with the reason, unless `force`."""
        t = _tracker(tracker, tracker_range, tracker_transverse, tracker_k)
        o = _options(_tricept.CalibrateOptions, options, measurements=os.fspath(measurements) if measurements is not None else "",
                     params=str(params), prior=bool(prior), loss=str(loss), frame=str(frame),
                     instrument=_numbers(instrument, 2, "instrument", "A, B [um, um/m]"), out=os.fspath(out) if out is not None else "", tracker=t,
                     poses=os.fspath(poses) if poses is not None else "",
                     points=os.fspath(points) if points is not None else "", points_unit=str(points_unit),
                     reference_temperature=float(reference_temperature), rank_tolerance=float(rank_tol),
                     min_singular_value=float(min_sv), force=bool(force), holdout=float(holdout))
        _set_measurements(o, commanded, measured, sigma, covariance, temperature)
        code, document, warnings = self._m._calibrate(o)
        if code == 3 and out is not None:  # refused: the fit failed its checks (the last warning says which)
            raise ValueError(warnings[-1])
        return _result(CalibrationResult, (code, document, warnings))

    @_analysis(_tricept.PlanOptions)
    def plan(self, poses: int, candidates: int = 2000, criterion: str = "D", sigma: float = 0.002, seed: int = 1,
             random_plans: int = 20, frame: str = "machine", out: Optional[str | os.PathLike] = None, **options) -> PlanResult:
        """`tricept-unc plan --json`: the `poses` to measure for a calibration, chosen from random
        `candidates` in the cube by an optimal-design `criterion`, against `random_plans` random ones."""
        return _result(PlanResult, self._m._plan(_options(_tricept.PlanOptions, options, poses=int(poses), candidates=int(candidates),
                                                criterion=str(criterion), sigma=float(sigma), seed=int(seed),
                                                random_plans=int(random_plans), frame=str(frame),
                                                out=os.fspath(out) if out is not None else "")))

    @_analysis(_tricept.Iso9283Options)
    def iso9283(self, cube: str = "largest", plane: int = 1, cycles: int = 30, machines: int = 1000, seed: int = 1,
                threads: int = 0, evaluate: Optional[str | os.PathLike] = None, bootstrap: int = 2000,
                spec_ap_um: float = 0.0, spec_rp_um: float = 0.0, frame: str = "machine",
                registration: Optional[ArrayLike] = None, unit: str = "mm", **options) -> Iso9283Result:
        """`tricept-unc iso9283 --json` (docs/acceptance.md): ISO 9283 pose accuracy AP and
        repeatability RP at the test cube's five poses (and AD, RD between two of them), predicted
        for `machines` machines built to the config, each tested `cycles` times; with `evaluate`
        (a CSV of measured cycles, pose,cycle,x,y,z), the measured figures beside the prediction,
        with bootstrap 95 % intervals, and the verdict against `spec_ap_um`, `spec_rp_um` when
        given (in the document: a failed verdict is not an exception); `frame="instrument"` with
        `registration` (wx, wy, wz, tx, ty, tz) [rad, mm] for cycles measured in an instrument's frame; `unit`
        the cycles' unit (mm, m, in or um). The file's commanded points (columns cx, cy, cz) are the
        test's poses where it gives them; cycles that miss their poses by more than 100 times the
        predicted AP are refused (ValueError, with the likely cause)."""
        o = _options(_tricept.Iso9283Options, options, cube=str(cube), plane=int(plane), cycles=int(cycles), machines=int(machines),
                     seed=int(seed), threads=int(threads), evaluate=os.fspath(evaluate) if evaluate is not None else "",
                     bootstrap=int(bootstrap), spec_ap_um=float(spec_ap_um), spec_rp_um=float(spec_rp_um), frame=str(frame),
                     registration=_numbers(registration, 6, "registration", "wx, wy, wz [rad], tx, ty, tz [mm]"),
                     unit=str(unit))
        return _result(Iso9283Result, self._m._iso9283(o))

    @_analysis(_tricept.Iso230Options)
    def iso230_2(self, axis: str = "x", through: Optional[ArrayLike] = None, cube: str = "largest", length: float = 0.0, targets: int = 5,
                 cycles: int = 5, machines: int = 1000, seed: int = 1, threads: int = 0,
                 evaluate: Optional[str | os.PathLike] = None, **options) -> Iso230Result:
        """`tricept-unc iso230-2 --json` (docs/acceptance.md): ISO 230-2 positioning accuracy and
        repeatability (E, M, R, A, B) along a line parallel to `axis` through `through` (X, Y, Z mm;
        default the test cube's centre) over `length` mm (default the cube's side), predicted for
        `machines` machines; with `evaluate` (a CSV target,cycle,direction,deviation [mm]) the
        measured test's figures."""
        o = _options(_tricept.Iso230Options, options, axis=str(axis), cube=str(cube), length=float(length), targets=int(targets),
                     cycles=int(cycles), machines=int(machines), seed=int(seed), threads=int(threads),
                     evaluate=os.fspath(evaluate) if evaluate is not None else "",
                     through=_numbers(through, 3, "through", "a point X, Y, Z [mm]"))
        return _result(Iso230Result, self._m._iso230_2(o))

    @_analysis(_tricept.Iso230_4Options)
    def iso230_4(self, centre: Optional[ArrayLike] = None, radius: float = 0.0, plane: str = "xy", points: int = 720,
                 machines: int = 1000, seed: int = 1, threads: int = 0, evaluate: Optional[str | os.PathLike] = None,
                 **options) -> Iso230_4Result:
        """`tricept-unc iso230-4 --json` (docs/acceptance.md): ISO 230-4's circular test (the double
        ballbar) about `centre` (X, Y, Z mm; default the test cube's centre) of radius `radius` mm
        (default half the cube's side) in `plane` (xy, yz or zx), predicted for `machines` machines
        (`feed` [mm/min] with `servo_gain` K1, K2, K3 [1/s]: through the rods' position loops); with
        `evaluate` (a CSV direction,angle,deviation [um]; `radius` needed) the measured test's G,
        G(b), H and F."""
        o = _options(_tricept.Iso230_4Options, options, radius=float(radius), plane=str(plane), points=int(points),
                     machines=int(machines), seed=int(seed), threads=int(threads),
                     evaluate=os.fspath(evaluate) if evaluate is not None else "",
                     centre=_numbers(centre, 3, "centre", "a point X, Y, Z [mm]"))
        return _result(Iso230_4Result, self._m._iso230_4(o))

    @_analysis(_tricept.MapsOptions, no_plots="plots=False")
    def maps(self, out: str | os.PathLike, grid: int = 40, samples: int = 16, face_grid: int = 41,
             slice: Optional[dict | str] = None, threads: int = 0, plots: bool = True, **options) -> MapsResult:
        """`tricept-unc maps --out OUT --json`: the paper's influence maps (its Figures 3-10) and the
        largest standard uncertainty on the cube's faces (and `slice`s, "z=750,x=0") as CSV files
        (and PNG plots with gnuplot, unless `plots=False`) in the folder `out`, which appears
        whole or not at all. Returns the document (the files it wrote in `files`)."""
        return _result(MapsResult, self._m._maps(_options(_tricept.MapsOptions, options, out=os.fspath(out), grid=int(grid),
                                                samples=int(samples), face_grid=int(face_grid), slice=_named_numbers(slice, "slice"),
                                                threads=int(threads), no_plots=not plots)))

    @_analysis(_tricept.SimulateOptions)
    def simulate(self, truth: str | os.PathLike, poses: int = 0, plan: Optional[str | os.PathLike] = None,
                 noise: float = 0.002, seed: int = 1, frame: str = "machine", registration: Optional[ArrayLike] = None,
                 tracker: Optional[ArrayLike] = None, tracker_range: Optional[ArrayLike] = None,
                 tracker_transverse: Optional[ArrayLike] = None, tracker_k: float = 2.0,
                 temperature_range: Optional[ArrayLike] = None, out: Optional[str | os.PathLike] = None, **options) -> str:
        """`tricept-unc simulate --truth TRUTH`: synthetic measurements of the true machine `truth`
        (a config) at `poses` random poses of this machine's cube, or at the commanded lengths of a
        `plan` (CSV), as the measurement CSV that `calibrate` reads; with `out`, written there
        (atomically) and its path returned, else returned as text. `iso9283=True` (with
        `iso_cycles`, `iso_cube`, `iso_plane`) gives ISO 9283 cycles instead."""
        o = _options(_tricept.SimulateOptions, options, truth=os.fspath(truth), poses=int(poses),
                     plan=os.fspath(plan) if plan is not None else "", noise=float(noise), seed=int(seed), frame=str(frame),
                     registration=_numbers(registration, 6, "registration", "wx, wy, wz [rad], tx, ty, tz [mm]"),
                     tracker=_tracker(tracker, tracker_range, tracker_transverse, tracker_k),
                     temperature_range=_numbers(temperature_range, 2, "temperature_range", "T1, T2 [degC]"),
                     out=os.fspath(out) if out is not None else "")
        code, text, warnings = self._m._simulate(o)
        _warn(warnings)
        return os.fspath(out) if out is not None else text

    @_analysis(_tricept.PathOptions, coverage_factor="k")
    def path(self, input: str | os.PathLike, format: str = "auto", tolerance_um: float = 0.0, densify: float = 0.0,
             chord: float = 0.01, work_offset: Optional[ArrayLike] = None, k: float = 2.0, skip_rapids: bool = False,
             by_line: bool = False, threads: int = 0, out: Optional[str | os.PathLike] = None, **options) -> PathResult:
        """`tricept-unc path INPUT --json`: the uncertainty at every point of a toolpath (a CSV with
        x, y, z [mm], or G-code) or, `by_line`, of every program line. The rows go to `out` (a CSV,
        atomically) when given, else they are returned as a numpy structured array with the
        command line's columns (`result.rows["u_max_um"]`); the summary is `result.summary`, the
        command line's document. For points as arrays, `Machine.uncertainty` is the batch call."""
        o = _options(_tricept.PathOptions, options, input=os.fspath(input), format=str(format), tolerance_um=float(tolerance_um),
                     densify=float(densify), chord=float(chord),
                     work_offset=_numbers(work_offset, 3, "work_offset", "G54's origin X, Y, Z [mm]"), coverage_factor=float(k),
                     skip_rapids=bool(skip_rapids), by_line=bool(by_line), threads=int(threads),
                     out=os.fspath(out) if out is not None else "")
        code, document, warnings, rows = self._m._path(o)
        _warn(warnings)
        table = None
        if out is None:
            text = rows.decode()
            lines = [l for l in text.splitlines() if l and not l.startswith("#")]
            names = lines[0].split(",") if lines else []
            columns = list(zip(*(l.split(",") for l in lines[1:]))) if len(lines) > 1 else [() for _ in names]
            arrays = []
            for c in columns:  # whole numbers (line, flags) as int64, numbers as float64, words (status) as text
                for dtype in (np.int64, np.float64, str):
                    try:
                        arrays.append(np.asarray(c, dtype=dtype))
                        break
                    except ValueError:
                        continue
            table = np.empty(len(lines) - 1 if lines else 0, dtype=[(n, a.dtype) for n, a in zip(names, arrays)])
            for n, a in zip(names, arrays):
                table[n] = a
        return PathResult(summary=document, rows=table)

    @_analysis(_tricept.ReportOptions, certify_tolerance="certify_tol")
    def report(self, out: str | os.PathLike, calibration: Optional[str | os.PathLike] = None, certify: bool = False,
               certify_tol: float = 1e-3, mc_trials: int = 100000, pdf: Optional[str | os.PathLike] = None,
               tolerance_um: float = 0.0, iso9283: Optional[str | os.PathLike] = None, spec_ap_um: float = 0.0,
               spec_rp_um: float = 0.0, **options) -> str:
        """`tricept-unc report --out OUT.html`: one self-contained HTML page of the whole analysis
        (with a `calibrate --json` document to report on, certified bounds, a PDF by headless
        Chromium; `tolerance_um` > 0: the summary judges U = 2 sqrt(lambda_max) against it; `iso9283`:
        measured ISO 9283 cycles beside the acceptance section's prediction).
        Returns the page's path."""
        o = _options(_tricept.ReportOptions, options, out=os.fspath(out), certify=bool(certify),
                     certify_tolerance=float(certify_tol), mc_trials=int(mc_trials), tolerance_um=float(tolerance_um),
                     calibration=os.fspath(calibration) if calibration is not None else "",
                     pdf=os.fspath(pdf) if pdf is not None else "",
                     iso9283=os.fspath(iso9283) if iso9283 is not None else "", spec_ap_um=float(spec_ap_um),
                     spec_rp_um=float(spec_rp_um))
        self._m._report(o)
        return os.fspath(out)


@_analysis(_tricept.DesignOptions, certify_tolerance="certify_tol")
def design(spec: str | os.PathLike, out: str | os.PathLike, threads: int = 0, resume: bool = False,
           seed: Optional[int] = None, certify: bool = False, certify_tol: float = 1e-3, **options) -> DesignResult:
    """`tricept-unc design SPEC --out OUT --json`: the best machines for a workspace and an accuracy
    (docs/design.md): screening, NSGA-II, the Pareto front (front.csv, front.json, front.svg and a
    config for each front design in `out`). Returns front.json's document."""
    o = _options(_tricept.DesignOptions, options, spec=os.fspath(spec), out=os.fspath(out), threads=int(threads),
                 resume=bool(resume), certify=bool(certify), certify_tolerance=float(certify_tol))
    if seed is not None:
        o.seed = int(seed)
    code, document, warnings = _tricept._design(o)
    if code != 0:
        raise KeyboardInterrupt if code >= 128 else RuntimeError(f"design: exit code {code}")
    return _result(DesignResult, (code, document, warnings))


@_analysis(_tricept.CompensateOptions, coverage_factor="k")
def compensate(calibration: str | os.PathLike, program: Optional[str | os.PathLike] = None,
               out: Optional[str | os.PathLike] = None, controller: Optional[str | os.PathLike] = None,
               table: Optional[str | os.PathLike] = None, step: float = 0.0, max_error_um: float = 0.0,
               chord: float = 0.001, densify: float = 0.0, work_offset: Optional[ArrayLike] = None, k: float = 2.0,
               threads: int = 0, **options) -> CompensationResult:
    """`tricept-unc compensate PROGRAM --calibration CAL --out OUT --json` (docs/controller.md): the
    program corrected for the calibrated machine whose controller keeps its nominal kinematics;
    or, with `table`, a volumetric compensation table (`step` mm or `max_error_um`). Returns the
    summary document; a refused input raises the command's error (ValueError, KinematicsError)."""
    path = lambda p: os.fspath(p) if p is not None else ""
    o = _options(_tricept.CompensateOptions, options, calibration=path(calibration), program=path(program), out=path(out),
                 controller=path(controller), table=path(table), step=float(step), max_error_um=float(max_error_um),
                 chord=float(chord), densify=float(densify), work_offset=_numbers(work_offset, 3, "work_offset", "G54's origin X, Y, Z [mm]"), coverage_factor=float(k),
                 threads=int(threads))
    code, document, warnings = _tricept._compensate(o)
    if code != 0:
        raise KeyboardInterrupt if code >= 128 else RuntimeError(f"compensate: exit code {code}")
    return _result(CompensationResult, (code, document, warnings))


@_analysis(_tricept.ValidateOptions)
def validate(calibration: str | os.PathLike, measurements: Optional[str | os.PathLike] = None,
             poses: Optional[str | os.PathLike] = None, points: Optional[str | os.PathLike] = None, points_unit: str = "mm",
             instrument: Optional[ArrayLike] = None, tracker: Optional[ArrayLike] = None, tracker_range: Optional[ArrayLike] = None,
             tracker_transverse: Optional[ArrayLike] = None, tracker_k: float = 2.0, frame: str = "machine",
             registration: Optional[ArrayLike] = None, reference_temperature: float = 20.0,
             commanded: Optional[ArrayLike] = None, measured: Optional[ArrayLike] = None, sigma: Optional[ArrayLike] = None,
             covariance: Optional[ArrayLike] = None, temperature: Optional[ArrayLike] = None, **options) -> ValidationResult:
    """`tricept-unc validate CAL.yaml MEAS.csv --json` (docs/calibration.md): the calibrated config
    checked on measurements it was not fitted to (the same files, arrays and options as `calibrate`). The
    document's `validation` has the mean squared Mahalanobis distance (expected 3) with its
    standard error, the share inside the 95 % ellipsoid and the verdict; an understated
    uncertainty is in the verdict, not an exception."""
    path = lambda p: os.fspath(p) if p is not None else ""
    t = _tracker(tracker, tracker_range, tracker_transverse, tracker_k)
    o = _options(_tricept.ValidateOptions, options, calibration=path(calibration), measurements=path(measurements), poses=path(poses),
                 points=path(points), points_unit=str(points_unit),
                 instrument=_numbers(instrument, 2, "instrument", "A, B [um, um/m]"), tracker=t, frame=str(frame),
                 registration=_numbers(registration, 6, "registration", "wx, wy, wz [rad], tx, ty, tz [mm]"), reference_temperature=float(reference_temperature))
    _set_measurements(o, commanded, measured, sigma, covariance, temperature)
    code, document, warnings = _tricept._validate(o)
    if code not in (0, 3):
        raise KeyboardInterrupt if code >= 128 else RuntimeError(f"validate: exit code {code}")
    return _result(ValidationResult, (code, document, warnings))


@dataclass
class HistoryTrend:
    """`History.trend`'s result (docs/history.md): the command line's `trend` document as arrays.

    - `dates`: the calibrations' dates (numpy datetime64[m]), `records` their numbers;
    - `deviations[name]`: a dict of arrays `dates`, `value`, `standard_uncertainty_fit`
      (the fit alone) and `standard_uncertainty` (the calibrated machine's) over the calibrations
      that identified it;
    - `changes`: one dict a consecutive pair (`from`, `to`, `chi2`, `dof`, `p_value`,
      `significant`, `deviations` largest |z| first);
    - `rates`, `rate_uncertainties`: the drift rates [unit/year] by deviation name (empty when
      not computed, `drift["reason"]` says why); `drift` the whole drift document;
    - `next_calibration`: the date the machine leaves `spec_um` with its 95 % interval, or None;
      `next_acceptance`: the date the ISO 9283 tests' AP_P reaches `spec_ap_um`, or None.
    """
    document: dict
    dates: np.ndarray
    records: np.ndarray
    deviations: dict
    changes: list
    rates: dict
    rate_uncertainties: dict
    drift: dict
    next_calibration: Optional[dict]
    next_acceptance: Optional[dict]

    def to_dict(self) -> dict:
        return self.document


class History:
    """A machine's calibrations and evaluated tests kept over time in a database (`tricept-unc
    history`, docs/history.md): a SQLite file, or a PostgreSQL `postgresql://` URI; None: the
    command line's default ($TRICEPT_HISTORY, else tricept-history.sqlite in the current folder).
    Every method is one transaction, as the command line's; a refused input raises ValueError."""

    def __init__(self, db: Optional[str | os.PathLike] = None):
        self.db = os.fspath(db) if db is not None else ""

    def _call(self, action: str, **fields) -> dict:
        o = _options(_tricept.HistoryOptions, db=self.db, **fields)
        token = _naming.set((_tricept.HistoryOptions, {}))
        try:
            code, document, warnings = _tricept._history(o, action)
        except ValueError as e:
            raise ValueError(_python_message(str(e), _tricept.HistoryOptions)) from None
        finally:
            _naming.reset(token)
        _warn(warnings, stacklevel=3)
        if code != 0:
            raise KeyboardInterrupt if code >= 128 else RuntimeError(f"history {action}: exit code {code}")
        return document

    def add(self, file: str | os.PathLike, machine: str, date: Optional[str] = None) -> int:
        """Stores a calibrated config (`calibrate(out=...)`) or an evaluated test's document
        (a file of validate's, iso9283's, iso230-2's or iso230-4's JSON); returns its record
        number. `date`: YYYY-MM-DD[THH:MM] (UTC) the measurement was made; None: now."""
        doc = self._call("add", file=os.fspath(file), machine=str(machine), date=str(date or ""))
        return int(doc["record"]["id"])

    def records(self, machine: Optional[str] = None, removed: bool = False, payload: bool = False) -> list:
        """The records (dicts: id, machine, date, kind, source, sha256, tool_version, added,
        removed), in date order; with `payload` (and a `machine`) each one's payload too."""
        if payload:
            if not machine:
                raise ValueError("records(payload=True): give machine")
            return self._call("export", machine=str(machine), removed=bool(removed))["records"]
        return self._call("list", machine=str(machine or ""), removed=bool(removed))["records"]

    def show(self, record: int) -> dict:
        """One record, with its payload."""
        return self._call("show", record=int(record))["record"]

    def remove(self, record: int) -> None:
        """Marks a record removed: kept in the database, left out of trends."""
        self._call("remove", record=int(record))

    def trend(self, machine: str, alpha: float = 0.01, spec_um: Optional[float] = None, spec_ap_um: Optional[float] = None) -> HistoryTrend:
        """The machine's trend: its deviations over time, the change tests between consecutive
        calibrations (significance level `alpha`), the drift rates, and with `spec_um` (a bound
        on sqrt(lambda_max(U_y)) over the cube [um]) the next calibration's date; with
        `spec_ap_um` (an ISO 9283 AP_P spec [um]) the date the evaluated tests reach it
        (`next_acceptance`)."""
        doc = self._call("trend", machine=str(machine), alpha=float(alpha), spec_um=float(spec_um or 0.0), spec_ap_um=float(spec_ap_um or 0.0))
        t = doc["trend"]
        devs = {}
        for name, points in t["deviations"].items():
            devs[name] = {"dates": np.array([p["date"] for p in points], dtype="datetime64[m]"),
                          **{k: np.array([p[k] for p in points], dtype=float) for k in ("value", "standard_uncertainty_fit", "standard_uncertainty")}}
        d = t["drift"]
        rates = {r["name"]: r["rate_per_year"] for r in d.get("rates", [])}
        us = {r["name"]: r["standard_uncertainty"] for r in d.get("rates", [])}
        return HistoryTrend(doc, np.array([c["date"] for c in t["calibrations"]], dtype="datetime64[m]"),
                            np.array([c["record"] for c in t["calibrations"]], dtype=np.int64), devs, t["changes"], rates, us, d,
                            t.get("next_calibration"), t.get("next_acceptance"))
