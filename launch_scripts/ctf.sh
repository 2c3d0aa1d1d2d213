#!/usr/bin/env bash
# ctf.sh: the main job. Builds the node set in release and starts eslas_sim,
# eslas_motivation, eslas_strategy and eslas_amaf (the CTF task's AMAF node, binary
# eslas_amaf_ctf of eslas_ctf: AMAF with the task's handcrafted skill set for --manual,
# otherwise the generic eslas_amaf's learned skills) as four ROS 2 processes over DDS, plus
# eslas_monitor (records every topic to MCAP, prints progress, writes results). The robot
# learns Capture-The-Flag from scratch for N pushes.
#
#   launch_scripts/ctf.sh [--pushes N] [--seed S] [--realtime] [--isolated] [--manual]
#                         [--hint] [--variant FILE] [--out DIR] [--no-record]
#
#   --pushes N    pushes to learn (default 30)
#   --seed S      seed of the simulator and the learners (default 1)
#   --realtime    free-running at real time instead of lockstep (lockstep is the default
#                 and runs as fast as the nodes answer)
#   --isolated    run all processes in a private network namespace (loopback only)
#   --manual      the paper's "manual" condition: AMAF serves the CTF task's handcrafted
#                 skill set (eslas_ctf::handcrafted, parameters handcrafted.*)
#   --hint        the learning-hint condition: AMAF also perceives the puck's approach way
#                 (puck0_approach), a designer hint (default: the paper's perception)
#   --variant F   a world variant applied after config/ctf.yaml (config/variants/*.yaml;
#                 repeatable)
#   --out DIR     results folder (default results/ctf-<date>). A folder of an earlier
#                 run holds its learned knowledge (state/): the nodes resume from it
#   --fresh       learn from scratch in an existing --out: its state/ is deleted first
#   --no-record   no MCAP recording
#   --set K:=V    one more ROS 2 parameter for every node (repeatable), e.g.
#                 --set episode_timeout_s:=120
#   --no-build    use the binaries as built (with --bin-dir DIR, default target/release)
#
# Discovery is loopback-only unless ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise.
# Ctrl-C stops all five processes cleanly; what was written is kept.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

pushes=30 seed=1 realtime=0 isolated=0 manual=0 hint=0 record=true out="" build=1 bin="" fresh=0
extra=() files=()
while [ $# -gt 0 ]; do
  case "$1" in
    --pushes) pushes=${2:?--pushes needs a number}; shift 2 ;;
    --seed) seed=${2:?--seed needs a number}; shift 2 ;;
    --realtime) realtime=1; shift ;;
    --isolated) isolated=1; shift ;;
    --manual) manual=1; shift ;;
    --hint) hint=1; shift ;;
    --variant) files+=(--params-file "$(cd "$(dirname "${2:?--variant needs a file}")" && pwd)/$(basename "$2")"); shift 2 ;;
    --out) out=${2:?--out needs a folder}; shift 2 ;;
    --no-record) record=false; shift ;;
    --fresh) fresh=1; shift ;;
    --set) extra+=(-p "${2:?--set needs K:=V}"); shift 2 ;;
    --no-build) build=0; shift ;;
    --bin-dir) bin=${2:?--bin-dir needs a folder}; shift 2 ;;
    -h|--help) sed -n '2,27p' "$0"; exit 0 ;;
    *) echo "ctf.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$pushes" in ''|*[!0-9]*) echo "ctf.sh: --pushes must be a whole number, got '$pushes'" >&2; exit 2 ;; esac
case "$seed" in ''|*[!0-9]*) echo "ctf.sh: --seed must be a whole number, got '$seed'" >&2; exit 2 ;; esac

only_lo() { [ -z "$(ip -o link show 2>/dev/null | awk -F': ' '$2 != "lo" {print $2}')" ]; }
build_all() {
  [ "$build" = 1 ] || return 0
  cargo build --release -q -p eslas_sim -p eslas_motivation -p eslas_strategy -p eslas_ctf -p eslas_experiment --bins
}
if [ "$isolated" = 1 ] && ! only_lo; then
  # Build outside the namespace (crates may need the network), then re-run inside it.
  build_all
  as_root=()
  [ "$(id -u)" = 0 ] || as_root=(--map-root-user)
  exec unshare --net "${as_root[@]}" -- bash -c '
    ip link set lo up
    ip link set lo multicast on
    ip route add 224.0.0.0/4 dev lo 2>/dev/null || true
    exec "$@"' isolated "$0" --pushes "$pushes" --seed "$seed" \
      $([ "$realtime" = 1 ] && echo --realtime) $([ "$manual" = 1 ] && echo --manual) \
      $([ "$record" = false ] && echo --no-record) $([ "$fresh" = 1 ] && echo --fresh) \
      ${out:+--out "$out"} --no-build \
      ${bin:+--bin-dir "$bin"} "${extra[@]/#-p/--set}"
fi

only_lo || build_all
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
[ -n "$bin" ] || bin="$root/target/release"
for b in eslas_sim eslas_motivation eslas_strategy eslas_amaf_ctf eslas_monitor; do
  [ -x "$bin/$b" ] || { echo "ctf.sh: $bin/$b is missing (build it, or drop --no-build)" >&2; exit 1; }
done
[ -n "$out" ] || out="results/ctf-$(date +%Y%m%d-%H%M%S)"
[ "$fresh" = 1 ] && rm -rf "$out/state"
if [ -n "$(ls -A "$out/state" 2>/dev/null)" ]; then
  echo "ctf.sh: resuming from the knowledge saved in $out/state (--fresh, or a new --out, learns from scratch)" >&2
fi
mkdir -p "$out/state" "$out/logs"
condition=learning; skills=learned
# train_offer: with the complete handcrafted skill set the strategy chooses among the
# skills only (eslas_strategy TrainOffer::UntilSkill; as eslas_experiment's manual condition)
train_offer=always
[ "$manual" = 1 ] && { condition=manual; skills=handcrafted; train_offer=until_skill; }
# the learning-hint condition (eslas_experiment --condition learning-hint): AMAF's objects
# with the approach way after the puck
amaf_hint=()
[ "$hint" = 1 ] && [ "$manual" = 0 ] && { condition=learning-hint; amaf_hint=(-p "perception.objects:=[goal, puck0, puck0_approach, robot]"); }
if [ "$realtime" = 1 ]; then lockstep=false; rtf=1.0; else lockstep=true; rtf=off; fi

common=(--ros-args --params-file "$root/config/ctf.yaml" "${files[@]}" -p "lockstep:=$lockstep" "${extra[@]}")
echo "ctf.sh: $condition, $pushes pushes, seed $seed, $([ "$lockstep" = true ] && echo lockstep || echo 'free-running at real time'); results in $out" >&2

pids=()
stop_all() {
  # SIGTERM: background children of a script ignore SIGINT (POSIX), and every node
  # shuts down cleanly on SIGTERM.
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
}
monitor=""
on_signal() {
  echo "ctf.sh: stopping" >&2
  # The monitor writes what it has (results, a closed MCAP file) before it exits.
  [ -z "$monitor" ] || { kill -TERM "$monitor" 2>/dev/null || true; wait "$monitor" 2>/dev/null || true; }
  stop_all
  exit 130
}
trap on_signal INT TERM

"$bin/eslas_monitor" "${common[@]}" -p "pushes:=$pushes" -p "out_dir:=$out" -p "record:=$record" \
  -p "condition:=$condition" -p "seed:=$seed" 2> >(tee "$out/logs/monitor.log" >&2) &
monitor=$!
"$bin/eslas_amaf_ctf" "${common[@]}" -p "seed:=$((seed * 7919 + 2))" -p "skills:=$skills" \
  "${amaf_hint[@]}" -p "persistence.path:=$out/state/amaf.json" 2>"$out/logs/amaf.log" &
pids+=($!)
"$bin/eslas_strategy" "${common[@]}" -p "seed:=$((seed * 104729 + 1))" -p "train_offer:=$train_offer" \
  -p "state_file:=$out/state/strategy.json" 2>"$out/logs/strategy.log" &
pids+=($!)
"$bin/eslas_motivation" "${common[@]}" 2>"$out/logs/motivation.log" &
pids+=($!)
"$bin/eslas_sim" "${common[@]}" -p "seed:=$seed" -p "real_time_factor:=$rtf" 2>"$out/logs/sim.log" &
pids+=($!)

status=0
wait "$monitor" || status=$?
stop_all
trap - INT TERM
exit "$status"
