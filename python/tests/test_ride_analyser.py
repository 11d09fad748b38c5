"""An independent ride analyser against the tool's ride figures.

From a trip CSV written by ``hoistopt simulate --full-rate-csv`` (column ``car_accel_mps2``, the car's
acceleration at every integration step) this script computes, with numpy only and none of the tool's
code:

- the ISO 2631-1:1997 ``Wk`` weighting (Annex A: band-limiting high-pass 0.4 Hz and low-pass 100 Hz,
  both two-pole with Q = 1/sqrt(2); a-v transition f3 = f4 = 12.5 Hz, Q4 = 0.63; upward step f5 = 2.37 Hz,
  Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91), each section discretised by the bilinear transform at 2048 Hz
  after linear resampling, filters starting at rest;
- the ISO 18738-1 peak-to-peak values: the peak of each complete half-cycle between two zero
  crossings, adjacent peaks summed, over the constant-acceleration, cruise and constant-deceleration
  regions of the motion profile (``hoistopt profile --json``), both peaks inside a region; a zero
  crossing is the passage of the weighted signal from above +D to below -D or back, D the tool's
  ``comfort.pp_dead_band`` (0, every sign change, by default), so that a wobble about zero inside the
  band splits no half-cycle;
- their maximum and A95 (nearest rank: the value of rank ceil(0.95 n) of the n values sorted).

It agrees within 5 % with ``simulation.json`` on a busy ride (``problems/seed-108m.toml``: coupled
drive, 0.05 mm runout and 1 % ripple) and on a quiet ride (``problems/midrise-60m.toml``: rigid
sheave, the profile alone), on the maximum and on the A95 of every case, with a 0.5 mm/s² dead band
(``comfort.pp_dead_band = 0.0005``), the quiet ride's cases whose A95 rests on fewer than 20 values
included; and on the busy ride without one (the default).

The CLI binary is ``$HOISTOPT_BIN`` or ``target/release/hoistopt`` of this repository.
"""

import json
import math
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("HOISTOPT_BIN", ROOT / "target" / "release" / "hoistopt"))
FS = 2048.0  # analysis rate [Hz]
DEAD_BAND = 0.5e-3  # half-width of the band about zero a crossing must pass, as set below [m/s²]
TOL = 0.05  # relative agreement asked of the two analysers [-]
TIGHT = 1.0e-5  # relative agreement observed to be far below the 5 % asked (see each test) [-]


def cli(*args):
    assert BIN.exists(), f"{BIN} missing: run `cargo build --release` first"
    r = subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


def biquad(b, a, fs):
    """Bilinear transform of the analog section (b2 s² + b1 s + b0) / (a2 s² + a1 s + a0)."""
    k = 2.0 * fs
    b2, b1, b0 = b
    a2, a1, a0 = a
    nb = np.array([b2 * k * k + b1 * k + b0, 2 * (b0 - b2 * k * k), b2 * k * k - b1 * k + b0])
    na = np.array([a2 * k * k + a1 * k + a0, 2 * (a0 - a2 * k * k), a2 * k * k - a1 * k + a0])
    return nb / na[0], na / na[0]


def wk_sections(fs):
    """ISO 2631-1 Annex A, Wk: the four analog sections as (numerator, denominator) in s."""
    w = lambda f: 2.0 * math.pi * f
    w1, w2, w3, w4, w5, w6 = w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35)
    q1 = q2 = 1.0 / math.sqrt(2.0)
    q4, q5, q6 = 0.63, 0.91, 0.91
    return [
        ((1.0, 0.0, 0.0), (1.0, w1 / q1, w1 * w1)),  # high-pass s² / (s² + w1 s/Q1 + w1²)
        ((0.0, 0.0, w2 * w2), (1.0, w2 / q2, w2 * w2)),  # low-pass w2² / (...)
        ((0.0, 1.0 / w3, 1.0), (1.0 / (w4 * w4), 1.0 / (q4 * w4), 1.0)),  # a-v transition
        ((1.0, w5 / q5, w5 * w5), (1.0, w6 / q6, w6 * w6)),  # upward step
    ]


def analog_gain(f):
    """|Wk(j 2 pi f)| of the analog sections."""
    s = 2j * math.pi * f
    g = 1.0
    for b, a in wk_sections(FS):
        g *= (b[0] * s * s + b[1] * s + b[2]) / (a[0] * s * s + a[1] * s + a[2])
    return abs(g)


def lfilter(b, a, x):
    """Direct form II transposed, zero initial state (the trip starts at rest at a = 0)."""
    y = np.empty_like(x)
    z1 = z2 = 0.0
    b0, b1, b2 = b
    _, a1, a2 = a
    for i, xi in enumerate(x):
        yi = b0 * xi + z1
        z1 = b1 * xi - a1 * yi + z2
        z2 = b2 * xi - a2 * yi
        y[i] = yi
    return y


def weighted(t, a):
    """Wk(a) on a uniform 2048 Hz grid from t[0] (linear resampling): (grid, weighted signal)."""
    n = int(math.floor((t[-1] - t[0]) * FS)) + 1
    tg = t[0] + np.arange(n) / FS
    x = np.interp(tg, t, a)
    for b, den in wk_sections(FS):
        bz, az = biquad(b, den, FS)
        x = lfilter(bz, az, x)
    return tg, x


def half_cycle_peaks(x, band=DEAD_BAND):
    """(index, value) of the largest |x| of each complete half-cycle: the samples beyond the band
    (|x| > band) grouped into runs of one side; a run that begins after a run of the other side
    begins a half-cycle, and the first and the last run are open (no crossing before or after)."""
    out = np.flatnonzero(np.abs(x) > band)
    if out.size == 0:
        return []
    side = np.sign(x[out])
    # Positions in `out` where the side flips: each is a crossing, the start of a run.
    starts = np.concatenate(([0], np.flatnonzero(side[1:] != side[:-1]) + 1, [out.size]))
    peaks = []
    # Runs between two crossings: every run but the first (no crossing before it) and the last.
    for r0, r1 in zip(starts[1:-2], starts[2:-1]):
        idx = out[r0:r1]
        k = int(idx[np.argmax(np.abs(x[idx]))])
        peaks.append((k, x[k]))
    return peaks


def pp_in_regions(tg, x, regions, band):
    pk = half_cycle_peaks(x, band)
    inside = lambda k: any(r0 <= tg[k] <= r1 for r0, r1 in regions)
    same = lambda k1, k2: any(r0 <= tg[k1] <= r1 and r0 <= tg[k2] <= r1 for r0, r1 in regions)
    return [abs(v1) + abs(v2) for (k1, v1), (k2, v2) in zip(pk[:-1], pk[1:]) if inside(k1) and same(k1, k2)]


def a95(values):
    v = sorted(values)
    return v[max(1, math.ceil(0.95 * len(v))) - 1]


def read_csv(path):
    with open(path) as f:
        head = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {h: data[:, i] for i, h in enumerate(head)}


def analyse(problem, band=0.0):
    """Per case: (label, the analyser's (max, A95, count), the tool's comfort figures), both with
    the dead band ``band`` [m/s²] (the shipped problems have no ``[comfort]`` table: it is added to a
    copy)."""
    out = Path(tempfile.mkdtemp(prefix="hoistopt-ride-"))
    if band > 0.0:
        text = Path(problem).read_text()
        assert "[comfort]" not in text
        problem = out / Path(problem).name
        problem.write_text(text + f"\n[comfort]\npp_dead_band = {band!r}\n")
    cli("simulate", "--full-rate-csv", "--out", out, problem)
    phases = json.loads(cli("profile", "--json", problem))["phases"]
    regions = [(p["start_s"], p["start_s"] + p["duration_s"]) for i, p in enumerate(phases) if i in (1, 3, 5) and p["duration_s"] > 0]
    sim = json.loads((out / "simulation.json").read_text())
    rows = []
    for c in sim["cases"]:
        d = read_csv(out / f"case-{c['label']}.csv")
        assert "car_accel_mps2" in d, "the CSV has the car's acceleration"
        tg, x = weighted(d["t_s"], d["car_accel_mps2"])
        pp = pp_in_regions(tg, x, regions, band)
        rows.append((c["label"], (max(pp), a95(pp), len(pp)), c["comfort"]))
    return rows


def test_the_analysers_wk_has_the_published_gain():
    # ISO 2631-1:1997 Table 3, Wk: 0.482 at 1 Hz, 0.418 at 0.5 Hz (within 2 %: the table is rounded
    # to three digits and its values are the analog weighting's).
    assert abs(analog_gain(1.0) - 0.482) <= 0.02 * 0.482, analog_gain(1.0)
    assert abs(analog_gain(0.5) - 0.418) <= 0.02 * 0.418, analog_gain(0.5)


def test_the_dead_band_keeps_a_sine_and_drops_the_noise():
    # Closed form: 3 Hz sine of 2 mm/s² for 2 s at 2048 Hz plus a ±0.2 mm/s² sample-to-sample flip:
    # 12 half-cycles, the first and last open, 10 peaks of |x| within 0.2 mm/s² of 2 mm/s²; without
    # the band the flip near each zero crossing adds half-cycles.
    t = np.arange(int(2 * FS)) / FS
    x = 2e-3 * np.sin(2 * math.pi * 3 * t) + 0.2e-3 * (-1.0) ** np.arange(t.size)
    pk = half_cycle_peaks(x)
    assert len(pk) == 10, len(pk)
    assert all(abs(abs(v) - 2e-3) <= 0.2e-3 + 1e-12 for _, v in pk)
    assert len(half_cycle_peaks(x, 0.0)) > 10


def test_busy_ride_seed_108m_agrees_within_5_percent():
    # Observed: the maxima and the A95 of every case agree to 3e-6 (the same signal, two
    # discretisations of Wk), with the band 103 to 140 p-p values per case, without it 105 to 144;
    # asserted at 1e-5 (the 5 % asked is far looser).
    for band in (DEAD_BAND, 0.0):
        for label, (mx, a, n), c in analyse(ROOT / "problems" / "seed-108m.toml", band):
            assert n >= 20, (label, n)
            assert n == c["vibration_pp_count"], (band, label, n, c["vibration_pp_count"])
            assert abs(mx - c["vibration_pp_max_mps2"]) <= TIGHT * c["vibration_pp_max_mps2"], (band, label, mx, c["vibration_pp_max_mps2"])
            assert abs(a - c["vibration_pp_a95_mps2"]) <= TIGHT * c["vibration_pp_a95_mps2"], (band, label, a, c["vibration_pp_a95_mps2"])


def test_quiet_ride_midrise_60m_agrees_within_5_percent():
    # Every case, the flagged ones included: with the 0.5 mm/s² dead band the µm/s² wobbles about
    # zero in the cruise split no half-cycle, so both analysers find the same half-cycles. Observed
    # (tool and this script alike): up-0.00 max 0.1232, A95 0.0933 from 67 values; up-1.00 max
    # 0.0884, A95 0.0884 from 5 values (flagged; 0.0011 without the band); down-0.00 max 0.1173, A95
    # 0.1173 from 5 values (flagged; 0.0525 without the band, where the band-less split of the
    # µm/s² wobbles gave this script 23 values and the tool 89); down-1.00 max 0.0789, A95 0.0789 from
    # 5 values (flagged; 0.0047 without the band). The two agree to 3e-6 on every figure (2.1e-6 at
    # most) and on every count. The maximum is asserted at 1e-5, the A95 at the 5 % asked.
    rows = analyse(ROOT / "problems" / "midrise-60m.toml", DEAD_BAND)
    assert any(c["vibration_pp_few_peaks"] for _, _, c in rows), "a quiet case is in the set"
    for label, (mx, a, n), c in rows:
        assert n == c["vibration_pp_count"], (label, n, c["vibration_pp_count"])
        assert abs(mx - c["vibration_pp_max_mps2"]) <= TIGHT * c["vibration_pp_max_mps2"], (label, mx, c["vibration_pp_max_mps2"])
        assert abs(a - c["vibration_pp_a95_mps2"]) <= TOL * c["vibration_pp_a95_mps2"], (label, a, c["vibration_pp_a95_mps2"])
