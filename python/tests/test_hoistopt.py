"""The Python package against the command-line tool: the same problem gives the same numbers.

The CLI binary is ``$HOISTOPT_BIN`` or ``target/release/hoistopt`` of this repository (``cargo build
--release`` makes it).
"""

import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import hoistopt

ROOT = Path(__file__).resolve().parents[2]
SHIPPED_SEED = ROOT / "problems" / "seed-108m.toml"


def _one_scenario(text):
    """The problem text without its [uncertainty] table: the one nominal scenario, four cases."""
    kept, skip = [], False
    for line in text.splitlines():
        if line.startswith("["):
            skip = line.strip() == "[uncertainty]"
        if not skip:
            kept.append(line)
    return "\n".join(kept) + "\n"


# The seed problem with one scenario (these tests count one series per load case), written once.
SEED = Path(tempfile.mkdtemp(prefix="hoistopt-tests-")) / "seed-108m.toml"
SEED.write_text(_one_scenario(SHIPPED_SEED.read_text()))
BIN = Path(os.environ.get("HOISTOPT_BIN", ROOT / "target" / "release" / "hoistopt"))


def cli(*args, **kw):
    assert BIN.exists(), f"{BIN} missing: run `cargo build --release` first"
    return subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True, **kw)


def read_csv(path):
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    cells = [l.split(",") for l in lines[1:]]
    return header, {name: [row[j] for row in cells] for j, name in enumerate(header)}


def test_simulate_arrays_are_the_cli_csv_columns(tmp_path):
    out = tmp_path / "sim"
    # The arrays hold every step: compare with the CLI's full-rate CSV.
    r = cli("simulate", SEED, "--out", out, "--full-rate-csv")
    assert r.returncode == 0, r.stderr
    p = hoistopt.load(SEED)
    series, summary = hoistopt.simulate(p)
    assert sorted(series) == sorted(p.cases) == ["down-0.00", "down-1.00", "up-0.00", "up-1.00"]
    decimals = dict(hoistopt.SERIES_COLUMNS)
    for label, cols in series.items():
        header, csv = read_csv(out / f"case-{label}.csv")
        # Same columns, same names, same order as the CLI's CSV.
        assert list(cols) == header
        for name, arr in cols.items():
            assert arr.dtype == np.float64 and arr.shape == (len(csv[name]),)
            d = decimals[name]
            # Rounded to the CSV's decimals, every value prints as the CLI's cell (Python and Rust
            # both round the exact binary value), so the parsed values agree to 1e-12 (they are
            # equal: observed max difference 0).
            printed = [f"{x:.{d}f}" for x in arr]
            assert printed == csv[name], f"{label} {name}"
            from_csv = np.array([float(c) for c in csv[name]])
            rounded = np.array([float(s) for s in printed])
            assert np.max(np.abs(rounded - from_csv)) <= 1e-12
            # And the full-precision arrays lie within half a printed unit of the CSV.
            assert np.max(np.abs(arr - from_csv)) <= 0.5 * 10.0**-d * (1 + 1e-9) + 1e-12
    # The summary is simulation.json, field for field.
    assert summary == json.loads((out / "simulation.json").read_text())


def test_simulate_design_and_cases_arguments(tmp_path):
    out = tmp_path / "sim"
    r = cli("simulate", SEED, "--frame-mass", "600", "--jerk", "1.2", "--out", out)
    assert r.returncode == 0, r.stderr
    p = hoistopt.load(SEED)
    series, summary = hoistopt.simulate(p, design={"frame_mass": 600.0, "jerk": 1.2},
                                        cases=["up-1.00"])
    assert list(series) == ["up-1.00"]
    cli_summary = json.loads((out / "simulation.json").read_text())
    assert summary["design"] == cli_summary["design"]
    up = [c for c in cli_summary["cases"] if c["label"] == "up-1.00"]
    assert summary["cases"] == up
    with pytest.raises(ValueError, match="not a case"):
        hoistopt.simulate(p, cases=["sideways-1.00"])
    # A refused override names the design dict's key (not the command line's flag), with its parts
    # as attributes; the CLI refuses the same value naming its flag, exit 2.
    with pytest.raises(ValueError) as e:
        hoistopt.simulate(p, design={"frame_mass": -5.0})
    assert str(e.value) == 'design["frame_mass"] -5 kg: must be positive'
    assert (e.value.key, e.value.value, e.value.unit, e.value.rule) == (
        "frame_mass", "-5", "kg", "must be positive")
    r = cli("simulate", SEED, "--frame-mass=-5", "--out", tmp_path / "bad")
    assert r.returncode == 2
    assert "--frame-mass -5 kg: must be positive" in r.stderr


def test_simulate_takes_any_registered_design_key(tmp_path):
    # `balance` has no flag of its own: the dict takes any key of the design registry, as
    # `simulate --design KEY=VALUE` does. q = 0.45 is the seed file's counterweight.balance, so the
    # counterweight (cabin + frame + q x rated load) is the same and the car acceleration agrees
    # with the baseline's to the last bit (the same arithmetic), and the CLI's summary agrees.
    p = hoistopt.load(SEED)
    base, _ = hoistopt.simulate(p, cases=["up-1.00"])
    series, summary = hoistopt.simulate(p, design={"balance": 0.45}, cases=["up-1.00"])
    a0 = base["up-1.00"]["car_accel_vib_mps2"]
    a1 = series["up-1.00"]["car_accel_vib_mps2"]
    assert a0.shape == a1.shape and np.max(np.abs(a1 - a0)) == 0.0
    assert summary["design"]["balance"] == 0.45
    out = tmp_path / "sim"
    r = cli("simulate", SEED, "--design", "balance=0.45", "--out", out)
    assert r.returncode == 0, r.stderr
    cli_summary = json.loads((out / "simulation.json").read_text())
    assert summary["design"] == cli_summary["design"]
    # Out of its range [0, 1] it is refused with its parts, in the dict's words and the CLI's.
    rule = "must lie in [0, 1] (counterweight = cabin + frame + q * rated_load)"
    with pytest.raises(ValueError) as e:
        hoistopt.simulate(p, design={"balance": 1.5})
    assert str(e.value) == f'design["balance"] 1.5: {rule}'
    assert (e.value.key, e.value.value, e.value.unit, e.value.rule) == ("balance", "1.5", "", rule)
    r = cli("simulate", SEED, "--design", "balance=1.5", "--out", tmp_path / "bad")
    assert r.returncode == 2 and f"--design balance 1.5: {rule}" in r.stderr
    # An unknown key lists the registered ones.
    with pytest.raises(ValueError, match=r"use frame_mass \[kg\], rope, rope_count"):
        hoistopt.simulate(p, design={"sheave": 0.64})


def test_problem_error_names_key_value_unit_rule(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SEED.read_text().replace("speed = 6.0", "speed = -6.0"))
    with pytest.raises(hoistopt.ProblemError) as e:
        hoistopt.load(bad)
    err = e.value
    assert isinstance(err, ValueError)
    assert (err.key, err.value, err.unit) == ("drive.speed", -6.0, "m/s")
    assert err.rule == "must be positive"
    assert err.errors[0]["key"] == "drive.speed"
    # The CLI refuses the same file with exit code 2 and the same key, value, unit and rule.
    r = cli("check", bad)
    assert r.returncode == 2
    assert "drive.speed = -6 m/s: must be positive" in r.stderr

    p = hoistopt.load(SEED)
    with pytest.raises(hoistopt.ProblemError) as e:
        p.with_values({"drive.speed": -1.0})
    assert (e.value.key, e.value.value, e.value.unit) == ("drive.speed", -1.0, "m/s")
    with pytest.raises(hoistopt.ProblemError) as e:
        p.with_values({"drive.sped": 1.0})
    assert e.value.key == "drive.sped"
    missing = tmp_path / "missing.toml"
    missing.write_text("[hoistway]\ntravel = 100.0\n")
    with pytest.raises(hoistopt.ProblemError) as e:
        hoistopt.load(missing)
    keys = {x["key"] for x in e.value.errors}
    assert {"hoistway.top_span", "drive.speed", "design"} <= keys


def test_with_values_sets_what_sweep_sets(tmp_path):
    p = hoistopt.load(SEED)
    # per_rope_mass = (cabin 800 + frame + load 1000) / 6 ropes at the full-load case: 320 kg per rope
    # gives a frame of 6 * 320 - 1800 = 120 kg.
    p320 = p.with_values({"per_rope_mass": 320.0})
    _, s = hoistopt.simulate(p320, cases=["up-1.00"])
    assert abs(s["design"]["frame_mass"] - 120.0) < 1e-9
    assert abs(s["cases"][0]["per_rope_mass_kg"] - 320.0) < 1e-9
    # Chained values accumulate; the original is unchanged.
    p2 = p320.with_values({"damping.rope_loss_time": 0.0})
    _, s2 = hoistopt.simulate(p2, cases=["up-1.00"])
    assert abs(s2["design"]["frame_mass"] - 120.0) < 1e-9
    # The sweep's row for the same point has the same vibration (sweep.csv prints 6 decimals).
    out = tmp_path / "sw"
    r = cli("sweep", SEED, "--set", "per_rope_mass=320", "--case", "up-1.00", "--out", out)
    assert r.returncode == 0, r.stderr
    header, csv = read_csv(out / "sweep.csv")
    pp = float(csv["vibration_pp_max_mps2"][0])
    assert abs(s["cases"][0]["comfort"]["vibration_pp_max_mps2"] - pp) <= 5e-7 + 1e-12


def test_profile_and_ropes_match_the_cli():
    p = hoistopt.load(SEED)
    prof = hoistopt.profile(p, dt=0.01)
    cli_prof = json.loads(cli("profile", SEED, "--json").stdout)
    for k in ["flight_time_s", "peak_velocity_mps", "phases", "jerks_mps3"]:
        assert prof[k] == cli_prof[k]
    # The sampled profile ends at the landing: travel H = 108 m, at rest.
    assert abs(prof["travel_m"][-1] - 108.0) < 1e-9 and abs(prof["velocity_mps"][-1]) < 1e-9
    assert abs(prof["t_s"][-1] - prof["flight_time_s"]) < 1e-12
    four = hoistopt.profile(p, jerk=[1.0, 1.5, 1.5, 1.0])
    assert four["jerks_mps3"] == [1.0, 1.5, 1.5, 1.0]
    cli_ropes = json.loads(cli("ropes", SEED, "--json").stdout)["ropes"]
    assert hoistopt.ropes(p) == cli_ropes
    assert "seed-13" in {r["id"] for r in hoistopt.ropes(p)}
    assert "seed-13" not in {r["id"] for r in hoistopt.ropes()}


def test_schema_is_the_shipped_file():
    shipped = json.loads((ROOT / "problem.schema.json").read_text())
    assert hoistopt.schema() == shipped


def _start_solve_in_thread(problem, token):
    box = {}

    def work():
        try:
            box["result"] = hoistopt.solve(problem, cancel=token)
        except BaseException as e:
            box["error"] = e

    t = threading.Thread(target=work)
    t.start()
    return t, box


def test_solve_releases_the_gil_and_a_thread_solve_cancels():
    p = hoistopt.load(SEED)
    token = hoistopt.CancelToken()
    t, box = _start_solve_in_thread(p, token)
    # While the solve runs (about 6 s single-threaded here), this thread keeps running Python: the GIL
    # is released. Observed: tens of thousands of iterations in 0.5 s.
    n, t0 = 0, time.monotonic()
    while time.monotonic() - t0 < 0.5:
        n += 1
    assert t.is_alive(), "the solve finished in 0.5 s: the cancel test would prove nothing"
    assert n > 1000
    t_cancel = time.monotonic()
    token.cancel()
    t.join(30)
    stopped = time.monotonic() - t_cancel
    assert not t.is_alive()
    assert isinstance(box.get("error"), hoistopt.Cancelled), box
    # The running simulations finish and every further evaluation returns at once: observed well
    # under a second; 10 s allows for a loaded machine.
    assert stopped < 10.0, stopped


def test_ctrl_c_stops_a_solve_in_the_main_thread():
    # The child restores Python's own Ctrl-C handler: a process started in the background of a
    # non-interactive shell (as CI scripts often are) inherits SIGINT as ignored, and Python then
    # installs no KeyboardInterrupt handler at all.
    code = textwrap.dedent(
        f"""
        import signal, sys, time, hoistopt
        signal.signal(signal.SIGINT, signal.default_int_handler)
        p = hoistopt.load({str(SEED)!r})
        print("ready", flush=True)
        t0 = time.monotonic()
        try:
            hoistopt.solve(p)
        except KeyboardInterrupt as e:
            print("interrupted", type(e).__name__, round(time.monotonic() - t0, 2), flush=True)
            sys.exit(130)
        print("finished", flush=True)
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(0.5)
    t_sig = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 130, out
    assert "interrupted Cancelled" in out
    assert time.monotonic() - t_sig < 15.0


def test_seed_study_example_reproduces_the_sweep(tmp_path):
    # examples/python/seed_study.py draws the seed paper's Fig. 5; its printed peaks are the CLI
    # sweep's (sweep.csv prints 6 decimals; the script 4 for m/s^2 and 3 for mm).
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "seed_study.py"),
                        str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "fig5.png").stat().st_size > 10_000
    rows = [l.split() for l in r.stdout.splitlines()[1:4]]
    out = tmp_path / "sw"
    s = cli("sweep", SEED, "--set", "per_rope_mass=320,390,460", "--set",
            "damping.rope_loss_time=0.003", "--case", "up-1.00", "--out", out)
    assert s.returncode == 0, s.stderr
    _, csv = read_csv(out / "sweep.csv")
    for i, row in enumerate(rows):
        assert float(row[0]) == float(csv["per_rope_mass"][i])
        assert abs(float(row[2]) - float(csv["peak_accel_vib_mps2"][i])) <= 5e-5 + 5e-7
        assert abs(float(row[3]) - 1e3 * float(csv["peak_disp_dyn_m"][i])) <= 5e-4 + 5e-7
        assert abs(float(row[4]) - float(csv["vibration_pp_max_mps2"][i])) <= 5e-5 + 5e-7


def test_solve_out_is_one_output_set(tmp_path):
    # solve(out=...) publishes the report as `hoistopt solve --out` does: one output set whose
    # manifest (first line "hoistopt output set 1: complete", then "fnv1a64 <digest> <bytes> <name>")
    # lists every file written, so a later run replaces the set whole.
    out = tmp_path / "report"
    hoistopt.solve(hoistopt.load(SEED), out=out)
    lines = (out / ".hoistopt-manifest").read_text().splitlines()
    assert lines[0] == "hoistopt output set 1: complete"
    listed = sorted(l.split(" ", 3)[3] for l in lines[1:])
    files = sorted(f.name for f in out.iterdir() if f.name != ".hoistopt-manifest")
    assert listed == files
    assert "results.json" in files and "report.md" in files


def test_problem_error_fields_are_the_library_fields(tmp_path):
    # A unit-slip refusal: 3 s of rope loss time lies outside the possible 0 to 0.2 s (the ms slip).
    bad = tmp_path / "slip.toml"
    bad.write_text(SEED.read_text().replace("rope_loss_time = 0.003", "rope_loss_time = 3.0"))
    with pytest.raises(hoistopt.ProblemError) as e:
        hoistopt.load(bad)
    err = e.value
    assert (err.key, err.value, err.unit) == ("damping.rope_loss_time", 3.0, "s")
    assert err.rule.startswith("outside the possible range 0 to 0.2 s")


def test_a_syntax_error_is_a_problem_error_named_toml(tmp_path):
    bad = tmp_path / "syntax.toml"
    bad.write_text("[hoistway\ntravel = 1\n")
    with pytest.raises(hoistopt.ProblemError) as e:
        hoistopt.load(bad)
    # The key `hoistopt check --json` gives a syntax error, no value, no unit.
    assert (e.value.key, e.value.value, e.value.unit) == ("toml", None, None)
    assert "line 1" in e.value.rule
