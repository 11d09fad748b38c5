#!/usr/bin/env bash
# Regenerates the seed study (reports/seed-108m/study/): the paper's Fig. 4, 5 and 6 with and without
# rope damping, a finer mass sweep, a jerk sweep, a solve, one corner of the design box, and the
# per-phase and per-mass tables quoted in study.md. Every figure and number comes from the commands
# below; run from anywhere:
#     bash reports/seed-108m/study.sh
# (set CARGO_TARGET_DIR as usual to reuse a build). study.md itself is written by hand from these outputs.
#
# The study is of the paper's model (docs/model.md sections 1-7): the car-side span alone on a rigid
# sheave, with the tension device's pull F on the car. The shipped problem file is more than that, so the
# script derives the paper's model from it at run time and simulates only the derived file, which it
# writes to study/paper-model.toml (the shipped file minus the tables listed here, every other line as
# shipped):
# - [machine] and [[machine.ripple]]: the coupled drive of model.md section 8 (sheave inertia on a speed
#   loop, runout, torque ripple); the paper's sheave is rigid and follows the profile exactly;
# - [counterweight]: the paper models the car side only (its equations (5)-(9) have one span and the car);
# - [uncertainty]: the rope loss-time scenarios (the paper has one model, no scenarios; they would also
#   rename the cases to up-1.00-s1, ... so that --case up-1.00 would not match).
# [compensation] tension stays: the car branch carries half the device's pull (model.md section 8.1,
# also without a counterweight), so the shipped 4000 N is the paper's pre-tension F = 2000 N on the car;
# the script stops if that no longer holds.
# Examples 02 and 03 read the shipped file (include_str!), so they are compiled here, unchanged except
# for that one path, against the derived file and the release library (rustc, same toolchain as cargo).
set -euo pipefail
cd "$(dirname "$0")/../.."
SHIPPED=problems/seed-108m.toml
OUT=reports/seed-108m/study
P=$OUT/paper-model.toml
TARGET=${CARGO_TARGET_DIR:-target}
hoistopt() { cargo run --release --quiet -- "$@"; }

# The paper's pre-tension F on the car [N], and the shipped device pull it needs (twice F, total).
PAPER_F=2000
pull=$(awk -F= '/^\[/{sec=$0} sec~/^\[compensation\]/ && $1~/^tension[ \t]*$/{split($2,v,"#"); print v[1]+0}' "$SHIPPED")
if [ "$(awk -v t="$pull" -v f="$PAPER_F" 'BEGIN{print (t == 2*f) ? "ok" : "no"}')" != ok ]; then
    echo "study.sh: $SHIPPED [compensation] tension = $pull N gives the car $pull/2 N, not the paper's F = $PAPER_F N" >&2
    exit 2
fi

rm -rf "$OUT"
mkdir -p "$OUT"

# The derived problem: drop the tables the paper's model lacks (header to next header), keep the rest;
# the schema directive is made relative to the study directory.
{
    echo "# DERIVED by reports/seed-108m/study.sh from $SHIPPED: the seed paper's own model (docs/model.md"
    echo "# sections 1-7: car side only, rigid sheave). Removed: [counterweight], [machine] with"
    echo "# [[machine.ripple]], [uncertainty]. Every other line is the shipped file's. Do not edit: regenerate."
    awk '
        /^[ \t]*\[/ {
            h = $0; sub(/^[ \t]*\[+[ \t]*/, "", h); sub(/[ \t]*\].*$/, "", h)
            drop = (h == "machine" || h ~ /^machine\./ || h == "counterweight" || h == "uncertainty")
        }
        !drop' "$SHIPPED" | sed 's|^#:schema \.\./problem\.schema\.json|#:schema ../../../problem.schema.json|'
} > "$P"
if grep -Eq '^[[:space:]]*\[+[[:space:]]*(machine|counterweight|uncertainty)' "$P"; then
    echo "study.sh: $P still has a table the paper's model lacks" >&2
    exit 2
fi
hoistopt check "$P" > "$OUT/paper-model-check.txt"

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

# The solve of the paper's model (study.md, "Solve report"): the design report without its four case
# CSVs (the reports/ size budget; the report links none of them, `hoistopt solve` writes them).
hoistopt solve "$P" --out "$OUT/solve" > "$OUT/solve.txt"
rm -f "$OUT"/solve/case-*.csv
EX=$(mktemp -d)
trap 'rm -rf "$EX"' EXIT
# The same solve with the rope loss time at 1 and 5 ms instead of the file's 3 ms (the range of the
# shipped [uncertainty]), each as its own model; only the summary printed by `solve` is kept.
if [ "$(grep -c '^rope_loss_time[[:space:]]*=' "$P")" != 1 ]; then
    echo "study.sh: $P does not set rope_loss_time exactly once" >&2
    exit 2
fi
for eta in 0.001 0.005; do
    sed "s/^rope_loss_time[[:space:]]*=[[:space:]]*[0-9.eE+-]*/rope_loss_time = $eta/" "$P" > "$EX/paper-model-eta-$eta.toml"
    hoistopt solve "$EX/paper-model-eta-$eta.toml" --out "$EX/solve-$eta" | grep -v '^wrote ' > "$OUT/solve-eta-$eta.txt"
done

# The lightest-rope corner of the design box (8 x 8x19S-FC-12, the lightest frame, the lowest jerk): an
# earlier search recommended it; study.md compares the solve's recommendation with it. Summary only.
hoistopt simulate "$P" --rope 8x19S-FC-12 --ropes 8 --frame-mass 300 --jerk 0.3 --out "$EX/corner" | grep -v '^wrote ' > "$OUT/corner-8x19S-FC-12.txt"

# Tables quoted in study.md: per-phase peaks and frequencies (example 02), single-mode estimates
# against the per-rope mass (example 03), both on the derived file.
cargo build --release --quiet --lib
for ex in 02_simulate_trip 03_parameter_study; do
    src=$(grep -c 'include_str!("../problems/seed-108m.toml")' "examples/$ex.rs" || true)
    if [ "$src" != 1 ]; then
        echo "study.sh: examples/$ex.rs no longer reads ../problems/seed-108m.toml once" >&2
        exit 2
    fi
    sed "s|include_str!(\"../problems/seed-108m.toml\")|include_str!(\"$PWD/$P\")|" "examples/$ex.rs" > "$EX/$ex.rs"
    rustc --edition 2021 -C opt-level=3 -L "dependency=$TARGET/release/deps" \
        --extern "hoistopt=$TARGET/release/libhoistopt.rlib" -o "$EX/$ex" "$EX/$ex.rs"
done
"$EX/02_simulate_trip" > "$OUT/phases.txt"
"$EX/03_parameter_study" > "$OUT/mass-estimates.txt"
echo "wrote $OUT"
