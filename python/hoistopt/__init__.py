"""hoistopt from Python: design tool for high-speed traction lifts (1:1 roping).

SI units throughout: m, kg, s, N (angles in degrees where the problem file has them).

    import hoistopt
    p = hoistopt.load("problems/seed-108m.toml")          # validated; raises ProblemError
    series, summary = hoistopt.simulate(p)                 # {case: {column: ndarray}}, simulation.json
    p2 = p.with_values({"per_rope_mass": 320.0})           # what `hoistopt sweep --set` accepts
    results = hoistopt.solve(p, out="reports/seed")        # results.json as a dict (+ the report)

Simulation and solve run with the GIL released. ``solve`` in the main thread stops on Ctrl-C
(KeyboardInterrupt); a solve in another thread stops when its ``cancel`` token is cancelled (for
example from the main thread's ``except KeyboardInterrupt``), raising ``Cancelled``.
"""

from __future__ import annotations

import os
import threading
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Union

from . import _native
from ._native import Cancelled, CancelToken, Problem, ProblemError

__all__ = [
    "Cancelled",
    "CancelToken",
    "Problem",
    "ProblemError",
    "SERIES_COLUMNS",
    "load",
    "profile",
    "ropes",
    "schema",
    "simulate",
    "solve",
]

__version__: str = _native.__version__

#: Time-series columns of ``simulate`` (the CLI's case CSV columns, same names) with the decimals the
#: CSV prints them with: ``[(name, decimals), ...]``.
SERIES_COLUMNS = list(_native.SERIES_COLUMNS)

PathLike = Union[str, "os.PathLike[str]"]


def load(path: PathLike) -> Problem:
    """Read and validate a problem file (TOML, SI units).

    Raises ``ProblemError`` (a ``ValueError``) with ``key``, ``value``, ``unit`` and ``rule`` of the
    first error and ``errors`` listing all of them, as ``hoistopt check`` reports them.
    """
    return _native.load(os.fspath(path))


def simulate(
    problem: Problem,
    design: Optional[Mapping[str, Any]] = None,
    cases: Optional[Sequence[str]] = None,
) -> Tuple[Dict[str, Dict[str, Any]], Dict[str, Any]]:
    """Simulate the baseline design in every load case (as ``hoistopt simulate``).

    ``design`` overrides baseline values by any registered design key: ``frame_mass`` [kg],
    ``rope`` (an id of ``ropes()``), ``rope_count``, ``balance`` (the counterweight balance ratio),
    ``jerk`` [m/s^3] (one value or four corner jerks), as ``simulate --design KEY=VALUE``. ``cases`` restricts the run to
    these case labels (e.g. ``["up-1.00"]``).

    Returns ``(series, summary)``: ``series[label][column]`` is a float64 NumPy array per column of
    the CLI's ``case-<label>.csv`` (``t_s`` [s], ``travel_m`` [m], ``span_m`` [m], ``velocity_mps``
    [m/s], ``accel_cmd_mps2``, ``car_accel_mps2``, ``car_accel_vib_mps2`` [m/s^2], ``car_disp_dyn_m``
    [m], ``tension_sheave_n`` [N]; z up) at full precision (the CSV rounds them to the decimals of
    ``SERIES_COLUMNS``); ``summary`` is ``simulation.json`` as a dict.
    """
    return _native.simulate(problem, None if design is None else dict(design),
                            None if cases is None else list(cases))


def solve(
    problem: Problem,
    out: Optional[PathLike] = None,
    cancel: Optional[CancelToken] = None,
) -> Dict[str, Any]:
    """Search the design space (as ``hoistopt solve``); returns ``results.json`` as a dict.

    With ``out``, the whole design report (report.md, report.html, results.json, plots, CSVs) is
    published into that directory as one output set, as ``hoistopt solve --out`` does: every file or
    none, listed in its ``.hoistopt-manifest``. Runs with the GIL released. Called from the main thread, Ctrl-C stops
    it within a fraction of a second and raises ``KeyboardInterrupt`` (``Cancelled``). From another
    thread, pass a ``CancelToken`` and call its ``cancel()`` to stop it (``Cancelled`` is raised in
    that thread). Results do not depend on either.
    """
    token = cancel if cancel is not None else CancelToken()
    target = None if out is None else os.fspath(out)
    if threading.current_thread() is not threading.main_thread():
        return _native.solve(problem, target, token)
    # Main thread: run the native solve in a worker and wait here, where Python delivers Ctrl-C.
    box: Dict[str, Any] = {}
    # The worker signals its end through an Event, not through Thread.join: a KeyboardInterrupt that
    # lands inside Thread.join can leave the thread's internal lock held, and a later join then never
    # returns (a race of CPython's threading module); Event.wait restores its lock on interruption.
    done = threading.Event()

    def work() -> None:
        try:
            box["result"] = _native.solve(problem, target, token)
        except BaseException as e:  # handed to the caller below
            box["error"] = e
        finally:
            done.set()

    worker = threading.Thread(target=work, name="hoistopt-solve", daemon=True)
    worker.start()
    try:
        while not done.wait(0.05):
            pass
    except KeyboardInterrupt:
        token.cancel()
        while not done.wait(0.05):
            pass
        raise Cancelled("solve interrupted (Ctrl-C)") from None
    if "error" in box:
        raise box["error"]
    return box["result"]


def profile(
    problem: Problem,
    jerk: Union[None, float, Sequence[float]] = None,
    dt: float = 0.01,
) -> Dict[str, Any]:
    """The jerk-limited motion profile of the baseline jerk, or of ``jerk`` [m/s^3] (one value or
    four corner jerks), as ``hoistopt profile --json``: ``flight_time_s`` [s], peaks, ``phases``; plus
    the profile sampled every ``dt`` [s] as NumPy arrays ``t_s`` [s], ``travel_m`` [m],
    ``velocity_mps`` [m/s], ``accel_mps2`` [m/s^2], ``jerk_mps3`` [m/s^3]."""
    return _native.profile(problem, jerk, dt)


def ropes(problem: Optional[Problem] = None) -> list:
    """The rope catalogue as a list of dicts (``id``, ``diameter`` [m], ``linear_density`` [kg/m],
    ``breaking_load`` [N], ``axial_stiffness`` [N], ...): the built-in ropes, plus and overridden by
    the problem's ``[[rope]]`` entries when ``problem`` is given."""
    return _native.ropes(problem)


def schema() -> Dict[str, Any]:
    """The JSON Schema of the problem file (``hoistopt schema``) as a dict."""
    return _native.schema()
