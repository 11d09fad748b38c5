"""An independent ride analyser against the tool's ride figures.

From a trip CSV written by ``hoistopt simulate --full-rate-csv`` (column ``car_accel_mps2``, the car's
acceleration at every integration step) this script computes, with numpy only and none of the tool's
code:

- the ISO 2631-1:1997 ``Wk`` weighting (Annex A: band-limiting high-pass 0.4 Hz and low-pass 100 Hz,
  both two-pole with Q = 1/sqrt(2); a-v transition f3 = f4 = 12.5 Hz, Q4 = 0.63; upward step f5 = 2.37 Hz,
  Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91), each section discretised by the bilinear transform at 2048 Hz
  after linear resampling, filters starting at rest;
- the ISO 18738-1 peak-to-peak values over the constant-acceleration, cruise and
  constant-deceleration regions of the motion profile (``hoistopt profile --json``): each region's
  samples taken as a record of their own (with the signal at the region's start and end, linearly
  interpolated), the peak of each half-cycle between two zero crossings and of the two edge segments
  (region start to first crossing, last crossing to region end), adjacent peaks summed; a zero crossing is the passage of the weighted signal from above +D to below -D or
  back, D the tool's ``comfort.pp_dead_band`` (0.5 mm/s² by default), so that a wobble about zero
  inside the band splits no half-cycle;
- their maximum and A95 (nearest rank: the value of rank ceil(0.95 n) of the n values sorted).

It agrees with ``simulation.json`` at the tool's default settings on a busy ride
(``problems/seed-108m.toml``: coupled drive, 0.05 mm runout and 1 % ripple) and on a quiet ride
(``problems/midrise-60m.toml``: rigid sheave, the profile alone), on the maximum, the A95 and the
count of every case, the quiet ride's cases whose A95 rests on fewer than 20 values included; and on
the busy ride without a dead band (``comfort.pp_dead_band = 0``).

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


def run_peaks(x, band=DEAD_BAND):
    """(index, value) of the largest |x| of every run of samples beyond the band (|x| > band) on one
    side, a run ending where the signal passes beyond the band on the other side: the half-cycles of
    the record ``x`` and its two open edge segments, in time order."""
    out = np.flatnonzero(np.abs(x) > band)
    if out.size == 0:
        return []
    side = np.sign(x[out])
    # Positions in `out` where the side flips: each is a crossing, the start of a run.
    starts = np.concatenate(([0], np.flatnonzero(side[1:] != side[:-1]) + 1, [out.size]))
    peaks = []
    for r0, r1 in zip(starts[:-1], starts[1:]):
        idx = out[r0:r1]
        k = int(idx[np.argmax(np.abs(x[idx]))])
        peaks.append((k, x[k]))
    return peaks


def half_cycle_peaks(x, band=DEAD_BAND):
    """The peaks of the complete half-cycles of ``x``: every run but the open first and last."""
    return run_peaks(x, band)[1:-1]


def pp_in_regions(tg, x, regions, band):
    """p-p values of each region's record, edge segments included: the signal at r0 (linear
    interpolation), the samples with r0 <= t <= r1, the signal at r1 (a value on a sample repeats it,
    which changes no peak)."""
    pp = []
    for r0, r1 in regions:
        sel = np.flatnonzero((tg >= r0) & (tg <= r1))
        rec = np.concatenate(([np.interp(r0, tg, x)], x[sel], [np.interp(r1, tg, x)]))
        pk = run_peaks(rec, band)
        pp += [abs(v1) + abs(v2) for (_, v1), (_, v2) in zip(pk[:-1], pk[1:])]
    return pp


def a95(values):
    v = sorted(values)
    return v[max(1, math.ceil(0.95 * len(v))) - 1]


def read_csv(path):
    with open(path) as f:
        head = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {h: data[:, i] for i, h in enumerate(head)}


def analyse(problem, band=None):
    """Per case: (label, the analyser's (max, A95, count), the tool's comfort figures), both with
    the dead band ``band`` [m/s²]: None is the tool's default (the shipped problems have no
    ``[comfort]`` table), a number is written into a copy's ``[comfort]`` table."""
    out = Path(tempfile.mkdtemp(prefix="hoistopt-ride-"))
    if band is not None:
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
        assert c["comfort"]["settings"]["pp_dead_band_mps2"] == (DEAD_BAND if band is None else band)
        tg, x = weighted(d["t_s"], d["car_accel_mps2"])
        pp = pp_in_regions(tg, x, regions, DEAD_BAND if band is None else band)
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


def test_a_region_record_counts_its_clipped_edges():
    # Closed form: A sin(2 pi t) at 2048 Hz over [0.375, 2.125] s starts at A sin(3 pi/4) = A/sqrt2
    # falling and ends at A sin(4.25 pi) = A/sqrt2 rising, crossing zero at 0.5, 1, 1.5, 2 s: peaks
    # A/sqrt2, -A, A, -A, A/sqrt2 and p-p A(1 + 1/sqrt2), 2A, 2A, A(1 + 1/sqrt2).
    a = 0.05
    tg = np.arange(int(3 * FS)) / FS
    x = a * np.sin(2 * math.pi * tg)
    pp = pp_in_regions(tg, x, [(0.375, 2.125)], DEAD_BAND)
    e = a / math.sqrt(2.0)
    want = [a + e, 2 * a, 2 * a, a + e]
    assert len(pp) == 4 and all(abs(v - w) <= 1e-12 for v, w in zip(pp, want)), pp


def test_busy_ride_seed_108m_agrees_within_5_percent():
    # Observed on the baseline design: the maxima and the A95 of every case agree to 4.2e-6 (the
    # same signal, two discretisations of Wk), 105 to 142 p-p values per case at the default band,
    # 107 to 148 without one; asserted at 1e-5 (the 5 % asked is far looser), the counts exactly.
    for band in (None, 0.0):
        for label, (mx, a, n), c in analyse(ROOT / "problems" / "seed-108m.toml", band):
            assert n >= 20, (label, n)
            assert n == c["vibration_pp_count"], (band, label, n, c["vibration_pp_count"])
            assert abs(mx - c["vibration_pp_max_mps2"]) <= TIGHT * c["vibration_pp_max_mps2"], (band, label, mx, c["vibration_pp_max_mps2"])
            assert abs(a - c["vibration_pp_a95_mps2"]) <= TIGHT * c["vibration_pp_a95_mps2"], (band, label, a, c["vibration_pp_a95_mps2"])


def test_quiet_ride_midrise_60m_agrees_within_5_percent():
    # Every case at the tool's default settings, the flagged ones included: with the 0.5 mm/s² dead
    # band the µm/s² wobbles about zero in the cruise split no half-cycle, so both analysers find the
    # same half-cycles, and each region's edge segments give a quiet cruise the p-p value of the
    # transient that reaches into it. Observed on the baseline design (both analysers): up-0.00 max
    # 0.1926, A95 0.1207 from 72 values; up-1.00 max = A95 = 0.1154 from 9 values; down-0.00 0.1563
    # from 10; down-1.00 0.1094 from 10 (the last three flagged: fewer than 20 values). The two agree
    # to 1.3e-6 on every figure and exactly on every count. The maximum is asserted at 1e-5, the A95
    # at the 5 % asked.
    rows = analyse(ROOT / "problems" / "midrise-60m.toml")
    assert any(c["vibration_pp_few_peaks"] for _, _, c in rows), "a quiet case is in the set"
    for label, (mx, a, n), c in rows:
        assert n == c["vibration_pp_count"], (label, n, c["vibration_pp_count"])
        assert abs(mx - c["vibration_pp_max_mps2"]) <= TIGHT * c["vibration_pp_max_mps2"], (label, mx, c["vibration_pp_max_mps2"])
        assert abs(a - c["vibration_pp_a95_mps2"]) <= TOL * c["vibration_pp_a95_mps2"], (label, a, c["vibration_pp_a95_mps2"])
