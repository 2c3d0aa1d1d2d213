#!/usr/bin/env bash
# results.sh: regenerates docs/RESULTS.md. Runs the paper's protocol (default 200
# experiments x 30 pushes) for every condition in one process each (eslas_experiment, no
# DDS), then combines them with eslas_report into docs/RESULTS.md and docs/figures/.
#
#   launch_scripts/results.sh [--experiments N] [--pushes K] [--seed S] [--out DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
experiments=200 pushes=30 seed=1 out=results/protocol
while [ $# -gt 0 ]; do
  case "$1" in
    --experiments) experiments=$2; shift 2 ;;
    --pushes) pushes=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "results.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
cargo build --release -q -p eslas_experiment -p eslas_amaf --bins
runs=()
for c in learning manual oracle smdp-q; do
  echo "results.sh: $c, $experiments x $pushes" >&2
  ./target/release/eslas_experiment --condition "$c" --experiments "$experiments" --pushes "$pushes" \
    --seed "$seed" --out "$out/$c"
  runs+=("$out/$c")
done
mkdir -p docs/figures
extra=$(mktemp)
if [ -x ./target/release/eslas_amaf_fig16 ]; then
  ./target/release/eslas_amaf_fig16 --out docs/figures >&2 && cat >>"$extra" <<'MD'
![Fig. 16: output chosen for "decrease the angle to the puck" (tangent, rotation)](figures/fig16_tangent.png)
![Fig. 16 rotation](figures/fig16_rotation.png)
MD
fi
./target/release/eslas_report --command "launch_scripts/results.sh --experiments $experiments --pushes $pushes --seed $seed" \
  --markdown docs/RESULTS.md --figures docs/figures --append "$extra" "${runs[@]}"
rm -f "$extra"
