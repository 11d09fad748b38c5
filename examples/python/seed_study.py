"""The seed paper's Fig. 5 from Python: the car's vibration acceleration and dynamic displacement on
the up trip at rated load for a suspended mass per rope of 320, 390 and 460 kg (problems/seed-108m.toml,
rope loss time 3 ms; the frame mass is set to match: 120, 540, 960 kg).

    pip install ./python matplotlib
    python examples/python/seed_study.py [OUT_DIR]      # writes OUT_DIR/fig5.png (default: .)

The same figures as `hoistopt sweep problems/seed-108m.toml --set per_rope_mass=320,390,460 --set
damping.rope_loss_time=0.003 --case up-1.00` (reports/seed-108m/study.md, "Fig. 5"): peak |a_vib|
0.051 / 0.071 / 0.088 m/s^2 and peak d_dyn 0.27 / 0.55 / 0.65 mm.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt
import numpy as np

import hoistopt

ROOT = Path(__file__).resolve().parents[2]
MASSES_KG = [320.0, 390.0, 460.0]


def main(out_dir: Path) -> None:
    problem = hoistopt.load(ROOT / "problems" / "seed-108m.toml")
    fig, (ax_a, ax_d) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    print("m per rope [kg]  frame [kg]  peak |a_vib| [m/s^2]  peak |d_dyn| [mm]  p-p max [m/s^2]")
    for m in MASSES_KG:
        # The file's [uncertainty] lists two rope loss times; one value is one scenario: the
        # study's 3 ms.
        p = problem.with_values({"per_rope_mass": m, "uncertainty.rope_loss_time": 0.003})
        series, summary = hoistopt.simulate(p, cases=["up-1.00"])
        (s,) = series.values()
        case = summary["cases"][0]
        t = s["t_s"]
        ax_a.plot(t, s["car_accel_vib_mps2"], label=f"{m:.0f} kg per rope", lw=0.9)
        ax_d.plot(t, s["car_disp_dyn_m"] * 1e3, label=f"{m:.0f} kg per rope", lw=0.9)
        print(
            f"{m:15.0f}  {summary['design']['frame_mass']:10.1f}  "
            f"{np.max(np.abs(s['car_accel_vib_mps2'])):20.4f}  "
            f"{np.max(np.abs(s['car_disp_dyn_m'])) * 1e3:17.3f}  "
            f"{case['comfort']['vibration_pp_max_mps2']:15.4f}"
        )
    ax_a.set_ylabel("a_vib [m/s²]")
    ax_a.set_title("Seed case, up trip at rated load: vibration acceleration of the car")
    ax_d.set_ylabel("d_dyn [mm]")
    ax_d.set_xlabel("t [s]")
    ax_d.set_title("Dynamic displacement of the car")
    for ax in (ax_a, ax_d):
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.tight_layout()
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "fig5.png"
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("."))
