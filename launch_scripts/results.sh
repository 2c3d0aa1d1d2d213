#!/usr/bin/env bash
# results.sh: regenerates docs/RESULTS.md. Runs the paper's protocol (default 200
# experiments x 30 pushes) in the base world (config/ctf.yaml: the paper's setting) for
# every condition, and a smaller protocol (default 32 x 30) in every world variant of
# config/variants/ for learning, manual and oracle, each in one process (eslas_experiment,
# no DDS); then combines them with eslas_report into docs/RESULTS.md and docs/figures/.
#
#   launch_scripts/results.sh [--experiments N] [--pushes K] [--seed S] [--out DIR]
#                             [--conditions "learning learning-hint manual oracle smdp-q"]
#                             [--variant-experiments N] [--variant-pushes K]
#                             [--variant-conditions "learning manual oracle"]
#                             [--variant-learning-experiments N]
#                             [--variants "arena8 noise3x ..." | --variants none]
#                             [--amaf-state FILE]
#                             [--learning-experiments N] [--learning-pushes K]
#                             [--long-experiments N] [--long-pushes K] [--resume]
#
# --resume: every eslas_experiment run resumes from the experiments it recorded in its
# output folder (an interrupted results.sh continues where it stopped; same build and
# configuration only, see nodes/experiment/README.md).
# Seeds: the evaluation seeds start at 1001 (settings are chosen on seeds 1-100 of the
# base world only; the variants and seeds from 1000 on are for evaluation).
# --learning-*: a smaller protocol for the (slow) learning conditions in the base world;
# the page says so. --variant-learning-experiments: the same for the learning conditions
# of the variants (default: --variant-experiments). --long-*: a longer run of the
# learning condition (default 64 x 60, from the same seed), reported per block of 10
# pushes in a section of its own: does the learner stay converged past the protocol's
# push 30? --long-experiments 0 leaves it out.
#
# Fig. 16 is drawn from an AMAF knowledge file (--amaf-state, default: the newest
# results/ctf-*/state/amaf.json that launch_scripts/ctf.sh left).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
experiments=200 pushes=30 seed=1001 out=results/protocol amaf_state="" lexp="" lpush=""
conditions="learning learning-hint manual oracle smdp-q"
vexp=32 vpush=30 vconditions="learning manual oracle" vlexp=""
variants=$(ls config/variants/*.yaml 2>/dev/null | xargs -n1 basename 2>/dev/null | sed 's/\.yaml$//' | tr '\n' ' ')
long_exp_default=64 long_push_default=60
long_exp=$long_exp_default long_push=$long_push_default
resume=()
while [ $# -gt 0 ]; do
  case "$1" in
    --experiments) experiments=$2; shift 2 ;;
    --pushes) pushes=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --conditions) conditions=$2; shift 2 ;;
    --variant-experiments) vexp=$2; shift 2 ;;
    --variant-pushes) vpush=$2; shift 2 ;;
    --variant-conditions) vconditions=$2; shift 2 ;;
    --variant-learning-experiments) vlexp=$2; shift 2 ;;
    --variants) variants=$2; [ "$variants" != none ] || variants=""; shift 2 ;;
    --amaf-state) amaf_state=$2; shift 2 ;;
    --learning-experiments) lexp=$2; shift 2 ;;
    --learning-pushes) lpush=$2; shift 2 ;;
    --long-experiments) long_exp=$2; shift 2 ;;
    --long-pushes) long_push=$2; shift 2 ;;
    --resume) resume=(--resume); shift ;;
    *) echo "results.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
cargo build --release -q -p eslas_experiment -p eslas_ctf --bins
runs=()
for c in $conditions; do
  e=$experiments p=$pushes
  case "$c" in learning*) e=${lexp:-$experiments}; p=${lpush:-$pushes} ;; esac
  echo "results.sh: base world, $c, $e x $p, seeds $seed-$((seed + e - 1))" >&2
  ./target/release/eslas_experiment --condition "$c" --experiments "$e" --pushes "$p" \
    --seed "$seed" --out "$out/worlds/base/$c" "${resume[@]}"
  runs+=("$out/worlds/base/$c")
done
for v in $variants; do
  for c in $vconditions; do
    e=$vexp
    case "$c" in learning*) e=${vlexp:-$vexp} ;; esac
    echo "results.sh: world $v, $c, $e x $vpush, seeds $seed-$((seed + e - 1))" >&2
    ./target/release/eslas_experiment --condition "$c" --experiments "$e" --pushes "$vpush" \
      --seed "$seed" --variant "config/variants/$v.yaml" --out "$out/worlds/$v/$c" "${resume[@]}"
  done
done
longer=()
if [ "$long_exp" -gt 0 ]; then
  echo "results.sh: learning, longer run, $long_exp x $long_push" >&2
  ./target/release/eslas_experiment --condition learning --experiments "$long_exp" \
    --pushes "$long_push" --seed "$seed" --out "$out/learning-long" "${resume[@]}"
  longer=(--longer "$out/learning-long")
fi
mkdir -p docs/figures
extra=$(mktemp)
[ -n "$amaf_state" ] || amaf_state=$(ls -t results/ctf-*/state/amaf.json 2>/dev/null | head -n 1 || true)
if [ -n "$amaf_state" ] && [ -f "$amaf_state" ]; then
  ./target/release/eslas_amaf_fig16 --state "$amaf_state" --config config/ctf.yaml --out-dir docs/figures >/dev/null
  cat >>"$extra" <<MD
Fig. 16 (from the AMAF knowledge in \`$amaf_state\`): the output the ERROR MINIMIZER chooses
for "decrease the angle to the puck" on a 30 x 30 grid (angle -pi..pi to the right, distance
0.3..6 m upward; red -100 %, white 0, blue +100 %). Tangent speed, then rotation speed:

![Fig. 16 tangent speed](figures/fig16_tangent.png) ![Fig. 16 rotation speed](figures/fig16_rotation.png)
MD
else
  echo "results.sh: no AMAF knowledge file (run launch_scripts/ctf.sh first): Fig. 16 skipped" >&2
fi
[ ! -f docs/robustness.md ] || { echo; sed 's/^# /## /' docs/robustness.md; } >>"$extra"
[ ! -f docs/benchmarks.md ] || { echo; sed 's/^# /## /' docs/benchmarks.md; } >>"$extra"
cmd="launch_scripts/results.sh --experiments $experiments --pushes $pushes --seed $seed"
[ "$vexp" = 32 ] && [ "$vpush" = 30 ] || cmd="$cmd --variant-experiments $vexp --variant-pushes $vpush"
[ -n "$variants" ] || cmd="$cmd --variants none"
[ -z "$lexp" ] || cmd="$cmd --learning-experiments $lexp"
[ -z "$lpush" ] || cmd="$cmd --learning-pushes $lpush"
[ -z "$vlexp" ] || cmd="$cmd --variant-learning-experiments $vlexp"
[ "$long_exp" = "$long_exp_default" ] && [ "$long_push" = "$long_push_default" ] || cmd="$cmd --long-experiments $long_exp --long-pushes $long_push"
./target/release/eslas_report --command "$cmd" --variants "$out/worlds" \
  --markdown docs/RESULTS.md --figures docs/figures --append "$extra" "${longer[@]}" "${runs[@]}"
rm -f "$extra"
