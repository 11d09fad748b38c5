#!/usr/bin/env bash
# Regenerates the seed study (reports/seed-108m/study/): the paper's Fig. 4, 5 and 6 with and without
# rope damping, and the per-phase and per-mass tables quoted in study.md. Every figure and number comes
# from the `cargo run --release` commands below; run from anywhere:
#     bash reports/seed-108m/study.sh
# (set CARGO_TARGET_DIR as usual to reuse a build). study.md itself is written by hand from these outputs.
# Caution: study.md's figures, tables and text are of the paper's model (its first note). On today's
# problem file (counterweight and coupled drive) this script gives other numbers (the Fig. 4 damped peak
# a_vib 0.098 m/s^2 instead of 0.071, undamped 0.117 instead of 0.627), so the shipped study/ is not
# regenerated with it until study.md is redone on that model. The shipped SVGs were re-encoded as
# compact paths (report::plot), drawing the same pixels, without rerunning.
set -euo pipefail
cd "$(dirname "$0")/../.."
P=problems/seed-108m.toml
OUT=reports/seed-108m/study
hoistopt() { cargo run --release --quiet -- "$@"; }

rm -rf "$OUT"
mkdir -p "$OUT"

# Fig. 4: the up trip at rated load (390 kg per rope), rope loss time 0 and the file's 3 ms.
hoistopt sweep "$P" --set damping.rope_loss_time=0,0.003 --case up-1.00 --out "$OUT/fig4"
# The same for the down trip (not in the paper; shows the energy trend of a lengthening span).
hoistopt sweep "$P" --set damping.rope_loss_time=0,0.003 --case down-1.00 --out "$OUT/fig4-down"

# Fig. 5: suspended mass per rope 320, 390, 460 kg (the frame mass is set to match, rated load).
hoistopt sweep "$P" --set per_rope_mass=320,390,460 --set damping.rope_loss_time=0.003 --case up-1.00 --out "$OUT/fig5-damped"
hoistopt sweep "$P" --set per_rope_mass=320,390,460 --set damping.rope_loss_time=0 --case up-1.00 --out "$OUT/fig5-undamped"

# Fig. 6: rope linear density 0.45, 0.58, 0.75 kg/m (EA held at the file's 6 MN).
hoistopt sweep "$P" --set rope.seed-13.linear_density=0.45,0.58,0.75 --set damping.rope_loss_time=0.003 --case up-1.00 --out "$OUT/fig6-damped"
hoistopt sweep "$P" --set rope.seed-13.linear_density=0.45,0.58,0.75 --set damping.rope_loss_time=0 --case up-1.00 --out "$OUT/fig6-undamped"

# A finer mass sweep (up trip, rated load, damped), for the trend against per-rope mass.
hoistopt sweep "$P" --set per_rope_mass=320,340,360,380,390,400,420,440,460,480,500,520,540,560,580,600 --set damping.rope_loss_time=0.003 --case up-1.00 --out "$OUT/mass-fine"

# The jerk-phase duration tau = a/j against the natural period: the baseline jerk swept around 0.5 m/s^3.
hoistopt sweep "$P" --set baseline.jerk=0.4,0.425,0.45,0.475,0.5,0.525,0.55,0.575,0.6,0.625,0.65,0.7,0.8 --set damping.rope_loss_time=0.003 --case up-1.00 --out "$OUT/jerk"

# Tables quoted in study.md: per-phase peaks and frequencies (example 02), single-mode estimates
# against the per-rope mass (example 03).
cargo run --release --quiet --example 02_simulate_trip > "$OUT/phases.txt"
cargo run --release --quiet --example 03_parameter_study > "$OUT/mass-estimates.txt"
echo "wrote $OUT"
