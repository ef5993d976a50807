# Type stubs of the package `idprtl` (docs/python.md). The classes are the C++ extension's
# (idprtl._idprtl); the functions are idprtl/api.py's.
import os
import threading
from typing import Any, Callable, Dict, List, Optional, Protocol, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]
FloatArray = npt.NDArray[np.float64]


class _CancelToken(Protocol):
    def is_set(self) -> bool: ...


class SpecError(ValueError):
    file: str
    key: str
    reason: str


class Problem:
    name: str
    description: str
    source: str
    spec_text: str
    formula: str
    formula_text: str
    state_names: List[str]
    input_names: List[str]
    n: int
    m: int
    p: int
    dt: float
    A: FloatArray
    B: FloatArray
    C: FloatArray
    eps: float
    chance_quantile: float
    initial_mean: FloatArray
    initial_covariance: FloatArray
    state_bounds: Tuple[FloatArray, FloatArray]
    predicates: List[Dict[str, Any]]
    warnings: List[str]


class Plan:
    def __init__(self, problem: Problem, inputs: npt.ArrayLike, loop_start: Optional[int] = ...) -> None: ...
    inputs: FloatArray
    means: Optional[FloatArray]
    covariances: Optional[FloatArray]
    estimate_covariances: Optional[FloatArray]
    expected_covariances: Optional[FloatArray]
    expected_estimate_covariances: Optional[FloatArray]
    feedback_gain: Optional[FloatArray]
    loop_start: Optional[int]
    steps: int
    cells: List[int]
    discrete_cells: List[List[str]]
    discrete_loop: Optional[int]
    spec: str
    source: str
    problem: Optional[Problem]
    def to_json(self) -> str: ...
    def _repr_html_(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @staticmethod
    def from_dict(d: Dict[str, Any], file_name: str = ...) -> "Plan": ...


class Result:
    status: str
    message: str
    proof: str
    proof_detail: str
    plan: Optional[Plan]
    statistics: Dict[str, Any]
    discrete_cells: List[List[str]]
    discrete_loop: Optional[int]
    statistical_certificate: Optional[Dict[str, Any]]
    task_success: Optional[Tuple[float, float, float]]
    def to_json(self) -> str: ...
    def _repr_html_(self) -> str: ...
    def __bool__(self) -> bool: ...


def load_spec(path: PathLike) -> Problem: ...
def load_spec_string(text: str, file_name: str = ...) -> Problem: ...
def load_plan(path: PathLike) -> Plan: ...
def load_plan_string(text: str, file_name: str = ...) -> Plan: ...
def solve(problem: Problem, seed: Optional[int] = ..., time_limit: Optional[float] = ...,
          max_bound: Optional[int] = ..., samples: Optional[int] = ..., *,
          progress: Optional[Callable[[Dict[str, Any]], Any]] = ...,
          cancel: Optional[_CancelToken] = ...) -> Result: ...
def verify(problem: Problem, plan: Plan) -> Tuple[bool, str]: ...
def simulate(problem: Problem, plan: Plan, runs: int = ..., seed: int = ..., threads: Optional[int] = ..., *,
             laps: Optional[int] = ..., feedback: bool = ...) -> Dict[str, Any]: ...
def plot(problem: Problem, plan: Optional[Plan], ax: Any = ..., dims: Any = ...,
         ellipse_every: int = ..., legend: bool = ..., title: Optional[str] = ...) -> Any: ...
def tune_process_allocator() -> bool: ...
