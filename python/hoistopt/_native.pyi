"""Type stubs of the compiled module (pyo3). Units: SI (m, kg, s, N)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
#: (column name, CSV decimals) of the time-series columns.
SERIES_COLUMNS: List[Tuple[str, int]]

class ProblemError(ValueError):
    """Invalid problem file or value."""

    #: Key path of the first error, e.g. ``"drive.speed"`` (``"toml"`` for a TOML syntax error, as
    #: ``hoistopt check --json`` names it).
    key: Optional[str]
    #: The offending value: a float when it is a number, else the text (a list, a word), None for a
    #: missing key or a syntax error. The library's field, not read back from the message.
    value: Union[float, str, None]
    #: Its unit, e.g. ``"m/s"`` (None when it has none).
    unit: Optional[str]
    #: The rule it breaks, e.g. ``"must be positive"``.
    rule: str
    #: Every error found: dicts with ``key``, ``value``, ``unit``, ``rule``.
    errors: List[Dict[str, Any]]

class Cancelled(KeyboardInterrupt):
    """A solve stopped by its cancel token or Ctrl-C."""

class Problem:
    """A validated problem file."""

    @property
    def title(self) -> Optional[str]: ...
    @property
    def path(self) -> str: ...
    @property
    def cases(self) -> List[str]:
        """Case labels, e.g. ``["up-0.00", "up-1.00", "down-0.00", "down-1.00"]``."""
    def with_values(self, values: Dict[str, float]) -> "Problem":
        """Set numeric keys (SI units) as ``hoistopt sweep --set`` does; ``per_rope_mass`` [kg] sets
        the frame mass. Raises ProblemError."""

class CancelToken:
    def __init__(self) -> None: ...
    def cancel(self) -> None: ...
    @property
    def cancelled(self) -> bool: ...

def load(path: str) -> Problem: ...
def simulate(
    problem: Problem,
    design: Optional[Dict[str, Any]] = None,
    cases: Optional[List[str]] = None,
) -> Tuple[Dict[str, Dict[str, npt.NDArray[np.float64]]], Dict[str, Any]]: ...
def solve(
    problem: Problem, out: Optional[str] = None, cancel: Optional[CancelToken] = None
) -> Dict[str, Any]: ...
def profile(
    problem: Problem, jerk: Union[None, float, Sequence[float]] = None, dt: float = 0.01
) -> Dict[str, Any]: ...
def ropes(problem: Optional[Problem] = None) -> List[Dict[str, Any]]: ...
def schema() -> Dict[str, Any]: ...
