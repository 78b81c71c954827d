# Type stubs of the package tricept (editors and type checkers); the docstrings are in __init__.py.
import enum
import os
from dataclasses import dataclass
from collections.abc import Mapping
from typing import Any, Iterator, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str
batch_architecture: str

class KinematicsError(RuntimeError): ...
class TriceptWarning(UserWarning): ...
class Cancelled(RuntimeError): ...

class Cancel:
    def __init__(self) -> None: ...
    def set(self) -> None: ...
    def clear(self) -> None: ...
    @property
    def is_set(self) -> bool: ...

class Status(enum.IntEnum):
    ok = 0
    out_of_stroke = 1
    unreachable = 2
    singular = 3
    ill_conditioned = 4
    not_converged = 5
    invalid_input = 6
    cancelled = 7
    behind_base = 8
    joint_limit = 9

ArrayLike = npt.ArrayLike
PathLike = Union[str, os.PathLike]

@dataclass(slots=True)
class IKResult:
    pose: np.ndarray
    rods: np.ndarray
    commanded: np.ndarray
    in_stroke: np.ndarray
    status: Any

@dataclass(slots=True)
class FKResult:
    point: np.ndarray
    pose: np.ndarray
    in_stroke: np.ndarray
    status: Any
    iterations: np.ndarray

@dataclass(slots=True)
class UncertaintyResult:
    covariance: np.ndarray
    standard_uncertainty: np.ndarray
    expanded_uncertainty: np.ndarray
    largest_standard_uncertainty: np.ndarray
    coverage_factor: float
    condition_number: np.ndarray
    rods: np.ndarray
    in_stroke: np.ndarray
    status: Any
    route: str

class _Record(Mapping[str, Any]):
    def __getattr__(self, name: str) -> Any: ...
    def __getitem__(self, key: str) -> Any: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int: ...
    def to_dict(self) -> dict[str, Any]: ...

class Result(_Record):
    exit_code: int
    warnings: tuple[str, ...]
    def __init__(self, document: dict, exit_code: int = ..., warnings: Sequence[str] = ...) -> None: ...
    @property
    def passed(self) -> Optional[bool]: ...
    @property
    def verdict(self) -> Optional[str]: ...
    command: str
    config: str
    status: str

class PointResult(Result):
    pose: Any
    rods: np.ndarray
    sensitivity: np.ndarray
    input_covariance: np.ndarray
    covariance: np.ndarray
    standard_uncertainty: np.ndarray
    expanded_uncertainty: np.ndarray
    coverage_factor: float
    largest_standard_uncertainty: float
    coverage_ellipsoid: Any

class SweepResult(Result):
    methods: Any
    largest_standard_uncertainty: Any

class CubeResult(Result):
    cube: Any

class McResult(Result):
    trials: int
    mean: np.ndarray
    covariance: np.ndarray
    validation: list

@dataclass(slots=True)
class StiffnessArrays:
    compliance: np.ndarray
    translational_stiffness: np.ndarray
    directions: np.ndarray
    rod_stiffness: np.ndarray
    deflection: Optional[np.ndarray]
    rod_force: Optional[np.ndarray]
    status: Any

class StiffnessResult(Result): ...

class BudgetResult(Result): ...

class CertifyResult(Result): ...

class CalibrationResult(Result):
    parameters: list
    covariance: np.ndarray
    fit: Any
    checks: Any

class PlanResult(Result): ...
class Iso9283Result(Result): ...
class Iso230Result(Result): ...
class Iso230_4Result(Result): ...
class MapsResult(Result):
    files: list
class DesignResult(Result): ...
class CompensationResult(Result): ...

class ValidationResult(Result):
    validation: Any

@dataclass
class PathResult:
    summary: dict[str, Any]
    rows: Optional[np.ndarray]
    def to_dict(self) -> dict[str, Any]: ...

class Machine:
    @staticmethod
    def paper() -> Machine: ...
    @staticmethod
    def from_yaml(path: PathLike) -> Machine: ...
    @staticmethod
    def from_dict(d: dict, source: str = ...) -> Machine: ...
    @property
    def source(self) -> str: ...
    @property
    def geometry(self) -> dict: ...
    @property
    def inputs(self) -> list[str]: ...
    @property
    def units(self) -> list[str]: ...
    @property
    def input_covariance(self) -> np.ndarray: ...
    @property
    def input_model(self) -> str: ...
    @property
    def workspace_cube(self) -> Optional[tuple[np.ndarray, float]]: ...
    @property
    def closed_form(self) -> bool: ...
    def ik(self, Q: ArrayLike, threads: int = ...) -> IKResult: ...
    def fk(self, rods: ArrayLike, threads: int = ...) -> FKResult: ...
    def sensitivity(self, Q: ArrayLike, route: str = ..., threads: int = ...,
                    nan_for_failed: bool = ...) -> np.ndarray: ...
    def covariance(self, Q: ArrayLike, route: str = ..., check_condition: bool = ..., threads: int = ...,
                   out: Optional[np.ndarray] = ..., nan_for_failed: bool = ...) -> np.ndarray: ...
    def uncertainty(self, Q: ArrayLike, k: float = ..., route: str = ..., check_condition: bool = ...,
                    threads: int = ..., nan_for_failed: bool = ...) -> UncertaintyResult: ...
    def point(self, Q: ArrayLike, k: float = ..., probability: Optional[float] = ...,
              ellipsoid_probability: float = ..., **options: Any) -> PointResult: ...
    def sweep(self, method: str = ..., grid: int = ..., samples: int = ..., threads: int = ...,
              coverage_factor: float = ..., spec_um: float = ..., **options: Any) -> SweepResult: ...
    def cube(self, check: bool = ..., certify: bool = ..., certify_tol: float = ..., threads: int = ...,
             **options: Any) -> CubeResult: ...
    def mc(self, Q: Optional[ArrayLike] = ..., trials: int = ..., seed: int = ..., probability: float = ...,
           digits: int = ..., threads: int = ..., cube: bool = ..., **options: Any) -> McResult: ...
    def budget(self, Q: Optional[ArrayLike] = ..., cube: bool = ..., grid: int = ..., tighten: Optional[str] = ...,
               **options: Any) -> BudgetResult: ...
    def stiffness(self, Q: ArrayLike, threads: int = ...) -> StiffnessArrays: ...
    def stiffness_analysis(self, Q: Optional[ArrayLike] = ..., cube: bool = ..., grid: int = ..., threads: int = ...,
                           **options: Any) -> StiffnessResult: ...
    def certify(self, tol: float = ..., threads: int = ..., coverage_factor: float = ..., spec_um: float = ...,
                **options: Any) -> CertifyResult: ...
    def calibrate(self, measurements: Optional[PathLike] = ..., params: str = ..., prior: bool = ..., loss: str = ...,
                  frame: str = ..., instrument: Optional[ArrayLike] = ..., out: Optional[PathLike] = ...,
                  tracker: Optional[ArrayLike] = ..., tracker_range: Optional[ArrayLike] = ...,
                  tracker_transverse: Optional[ArrayLike] = ..., tracker_k: float = ...,
                  poses: Optional[PathLike] = ..., points: Optional[PathLike] = ..., points_unit: str = ...,
                  reference_temperature: float = ..., rank_tol: float = ..., min_sv: float = ..., force: bool = ...,
                  holdout: float = ..., commanded: Optional[ArrayLike] = ..., measured: Optional[ArrayLike] = ...,
                  sigma: Optional[ArrayLike] = ..., covariance: Optional[ArrayLike] = ...,
                  temperature: Optional[ArrayLike] = ..., **options: Any) -> CalibrationResult: ...
    def plan(self, poses: int, candidates: int = ..., criterion: str = ..., sigma: float = ..., seed: int = ...,
             random_plans: int = ..., frame: str = ..., out: Optional[PathLike] = ...,
             **options: Any) -> PlanResult: ...
    def iso9283(self, cube: str = ..., plane: int = ..., cycles: int = ..., machines: int = ..., seed: int = ...,
                threads: int = ..., evaluate: Optional[PathLike] = ..., bootstrap: int = ..., spec_ap_um: float = ...,
                spec_rp_um: float = ..., frame: str = ..., registration: Optional[ArrayLike] = ..., unit: str = ...,
                **options: Any) -> Iso9283Result: ...
    def iso230_2(self, axis: str = ..., through: Optional[ArrayLike] = ..., cube: str = ..., length: float = ...,
                 targets: int = ..., cycles: int = ..., machines: int = ..., seed: int = ..., threads: int = ...,
                 evaluate: Optional[PathLike] = ..., **options: Any) -> Iso230Result: ...
    def iso230_4(self, centre: Optional[ArrayLike] = ..., radius: float = ..., plane: str = ..., points: int = ...,
                 machines: int = ..., seed: int = ..., threads: int = ..., evaluate: Optional[PathLike] = ...,
                 **options: Any) -> Iso230_4Result: ...
    def maps(self, out: PathLike, grid: int = ..., samples: int = ..., face_grid: int = ...,
             slice: Optional[str] = ..., threads: int = ..., plots: bool = ..., **options: Any) -> MapsResult: ...
    def simulate(self, truth: PathLike, poses: int = ..., plan: Optional[PathLike] = ..., noise: float = ...,
                 seed: int = ..., frame: str = ..., registration: Optional[ArrayLike] = ...,
                 tracker: Optional[ArrayLike] = ..., tracker_range: Optional[ArrayLike] = ...,
                 tracker_transverse: Optional[ArrayLike] = ..., tracker_k: float = ...,
                 temperature_range: Optional[ArrayLike] = ..., out: Optional[PathLike] = ...,
                 **options: Any) -> str: ...
    def path(self, input: PathLike, format: str = ..., tolerance_um: float = ..., densify: float = ...,
             chord: float = ..., work_offset: Optional[ArrayLike] = ..., k: float = ..., skip_rapids: bool = ...,
             by_line: bool = ..., threads: int = ..., out: Optional[PathLike] = ...,
             **options: Any) -> PathResult: ...
    def report(self, out: PathLike, calibration: Optional[PathLike] = ..., certify: bool = ...,
               certify_tol: float = ..., mc_trials: int = ..., pdf: Optional[PathLike] = ...,
               tolerance_um: float = ..., iso9283: Optional[PathLike] = ..., spec_ap_um: float = ...,
               spec_rp_um: float = ..., **options: Any) -> str: ...

def design(spec: PathLike, out: PathLike, threads: int = ..., resume: bool = ..., seed: Optional[int] = ...,
           certify: bool = ..., certify_tol: float = ..., **options: Any) -> DesignResult: ...
def compensate(calibration: PathLike, program: Optional[PathLike] = ..., out: Optional[PathLike] = ...,
               controller: Optional[PathLike] = ..., table: Optional[PathLike] = ..., step: float = ...,
               max_error_um: float = ..., chord: float = ..., densify: float = ...,
               work_offset: Optional[ArrayLike] = ..., k: float = ..., threads: int = ...,
               **options: Any) -> CompensationResult: ...
def validate(calibration: PathLike, measurements: Optional[PathLike] = ..., poses: Optional[PathLike] = ...,
             points: Optional[PathLike] = ..., points_unit: str = ..., instrument: Optional[ArrayLike] = ...,
             tracker: Optional[ArrayLike] = ..., tracker_range: Optional[ArrayLike] = ...,
             tracker_transverse: Optional[ArrayLike] = ..., tracker_k: float = ..., frame: str = ...,
             registration: Optional[ArrayLike] = ..., reference_temperature: float = ...,
             commanded: Optional[ArrayLike] = ..., measured: Optional[ArrayLike] = ...,
             sigma: Optional[ArrayLike] = ..., covariance: Optional[ArrayLike] = ...,
             temperature: Optional[ArrayLike] = ..., **options: Any) -> ValidationResult: ...

@dataclass
class HistoryTrend:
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
    def to_dict(self) -> dict: ...

class History:
    db: str
    def __init__(self, db: Optional[PathLike] = ...) -> None: ...
    def add(self, file: PathLike, machine: str, date: Optional[str] = ...) -> int: ...
    def records(self, machine: Optional[str] = ..., removed: bool = ..., payload: bool = ...) -> list: ...
    def show(self, record: int) -> dict: ...
    def remove(self, record: int) -> None: ...
    def trend(self, machine: str, alpha: float = ..., spec_um: Optional[float] = ..., spec_ap_um: Optional[float] = ...) -> HistoryTrend: ...
