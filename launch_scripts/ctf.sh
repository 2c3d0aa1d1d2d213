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
#                 run holds its learned knowledge (state/): the nodes resume from it, and
#                 this run's results go to DIR/run-2 (run-3, ...) beside the earlier ones,
#                 which are never overwritten
#   --fresh       learn from scratch in an existing --out: its state/ is deleted first
#   --stall-timeout S  lockstep: stop the set when no tick progresses for S wall seconds
#                 (default 6; 0 = never)
#   --no-record   no MCAP recording
#   --set K:=V    one more ROS 2 parameter for every node (repeatable), e.g.
#                 --set episode_timeout_s:=120
#   --no-build    use the binaries as built (with --bin-dir DIR, default target/release)
#
# Discovery is loopback-only unless ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise.
# Ctrl-C stops all five processes cleanly; what was written is kept.
# Supervision: when a node exits, or (lockstep) no tick progresses for --stall-timeout
# seconds, ctf.sh names the node, prints the last lines of its log, stops the set and
# exits 1. Each node's dropped messages (per topic and reason) go into summary.json.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

pushes=30 seed=1 realtime=0 isolated=0 manual=0 hint=0 record=true out="" build=1 bin="" fresh=0 stall=6
extra=() variants=()
while [ $# -gt 0 ]; do
  case "$1" in
    --pushes) pushes=${2:?--pushes needs a number}; shift 2 ;;
    --seed) seed=${2:?--seed needs a number}; shift 2 ;;
    --realtime) realtime=1; shift ;;
    --isolated) isolated=1; shift ;;
    --manual) manual=1; shift ;;
    --hint) hint=1; shift ;;
    --variant) variants+=("$(cd "$(dirname "${2:?--variant needs a file}")" && pwd)/$(basename "$2")"); shift 2 ;;
    --out) out=${2:?--out needs a folder}; shift 2 ;;
    --no-record) record=false; shift ;;
    --fresh) fresh=1; shift ;;
    --stall-timeout) stall=${2:?--stall-timeout needs seconds}; shift 2 ;;
    --set) extra+=(-p "${2:?--set needs K:=V}"); shift 2 ;;
    --no-build) build=0; shift ;;
    --bin-dir) bin=${2:?--bin-dir needs a folder}; shift 2 ;;
    -h|--help) sed -n '2,39p' "$0"; exit 0 ;;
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
  # the same options again, as an array (paths with spaces stay one word)
  again=(--pushes "$pushes" --seed "$seed" --no-build --stall-timeout "$stall")
  [ "$realtime" = 1 ] && again+=(--realtime)
  [ "$manual" = 1 ] && again+=(--manual)
  [ "$record" = false ] && again+=(--no-record)
  [ "$fresh" = 1 ] && again+=(--fresh)
  [ "$hint" = 1 ] && again+=(--hint)
  for v in "${variants[@]}"; do again+=(--variant "$v"); done
  [ -n "$out" ] && again+=(--out "$out")
  [ -n "$bin" ] && again+=(--bin-dir "$bin")
  again+=("${extra[@]/#-p/--set}")
  exec unshare --net "${as_root[@]}" -- bash -c '
    ip link set lo up
    ip link set lo multicast on
    ip route add 224.0.0.0/4 dev lo 2>/dev/null || true
    exec "$@"' isolated "$0" "${again[@]}"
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
# The results of this run: $out, or beside an earlier run's results (never over them).
run="$out"
if [ -e "$out/pushes.csv" ] || [ -e "$out/summary.json" ]; then
  n=2
  while [ -e "$out/run-$n" ]; do n=$((n + 1)); done
  run="$out/run-$n"
  echo "ctf.sh: $out holds an earlier run's results; this run's go to $run" >&2
fi
logs="$run/logs"
mkdir -p "$out/state" "$logs"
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

files=()
for v in "${variants[@]}"; do files+=(--params-file "$v"); done
common=(--ros-args --params-file "$root/config/ctf.yaml" "${files[@]}" -p "lockstep:=$lockstep" "${extra[@]}")
echo "ctf.sh: $condition, $pushes pushes, seed $seed, $([ "$lockstep" = true ] && echo lockstep || echo 'free-running at real time'); results in $run" >&2

pids=() names=()
stop_all() { # stop_all [SIGNAL]: the sim first, then the layers with SIGNAL (default TERM)
  # SIGTERM: background children of a script ignore SIGINT (POSIX), and every node
  # shuts down cleanly on SIGTERM (SIGCONT first: a stopped node cannot take it). The sim
  # stops first, so the layers answer its last perception and all save the same tick.
  # SIGUSR1 (after a node died or hung): the layers stop without their last save, so the
  # knowledge files keep the last checkpoint common to all. A node that has not exited
  # 3 s after its signal (hung) is killed.
  local sig=${1:-TERM} n=${#pids[@]}
  [ "$n" -gt 0 ] || return 0
  stop_pid "${pids[$((n - 1))]}" TERM
  sleep 0.3
  for p in "${pids[@]:0:$((n - 1))}"; do kill -CONT "$p" 2>/dev/null || true; kill "-$sig" "$p" 2>/dev/null || true; done
  for p in "${pids[@]:0:$((n - 1))}"; do stop_pid "$p" ""; done
}
stop_pid() { # stop_pid PID SIGNAL: send SIGNAL (none if empty), wait at most 3 s, then kill
  local p=$1 end=$((SECONDS + 3))
  [ -z "$2" ] || { kill -CONT "$p" 2>/dev/null || true; kill "-$2" "$p" 2>/dev/null || true; }
  while kill -0 "$p" 2>/dev/null && [ "$SECONDS" -lt "$end" ]; do sleep 0.1; done
  if kill -0 "$p" 2>/dev/null; then
    echo "ctf.sh: pid $p did not stop: killed" >&2
    kill -KILL "$p" 2>/dev/null || true
  fi
  wait "$p" 2>/dev/null || true
}
monitor=""
stop_monitor() {
  # The monitor writes what it has (results, a closed MCAP file) before it exits.
  [ -z "$monitor" ] || { kill -TERM "$monitor" 2>/dev/null || true; wait "$monitor" 2>/dev/null || true; }
}
on_signal() {
  echo "ctf.sh: stopping" >&2
  stop_monitor
  stop_all
  merge_drops
  exit 130
}
# Each node's drop counts (logs/<node>.drops.json, written at its shutdown) into
# summary.json as "dropped": {node: {topic: {reason: count}}}.
merge_drops() {
  [ -e "$run/summary.json" ] || return 0
  python3 - "$run/summary.json" "$logs" <<'PY' || echo "ctf.sh: could not add the drop counts to summary.json" >&2
import glob, json, os, sys
path, logs = sys.argv[1], sys.argv[2]
with open(path) as f:
    summary = json.load(f)
dropped = {}
for p in sorted(glob.glob(os.path.join(logs, "*.drops.json"))):
    with open(p) as f:
        d = json.load(f)
    dropped[d["node"]] = {"total": d["total"], "topics": d["topics"]}
summary["dropped"] = dropped
with open(path + ".tmp", "w") as f:
    json.dump(summary, f, indent=2)
    f.write("\n")
os.replace(path + ".tmp", path)
PY
}
trap on_signal INT TERM

start() { # start NAME CMD...: a node of the set, its log in logs/NAME.log
  local name=$1; shift
  "$@" -p "drops_file:=$logs/$name.drops.json" 2>"$logs/$name.log" &
  pids+=($!) names+=("$name")
}
"$bin/eslas_monitor" "${common[@]}" -p "pushes:=$pushes" -p "out_dir:=$run" -p "record:=$record" \
  -p "condition:=$condition" -p "seed:=$seed" -p "stall_timeout_s:=$stall" \
  -p "drops_file:=$logs/monitor.drops.json" 2> >(tee "$logs/monitor.log" >&2) &
monitor=$!
# Knowledge that survives crashes (docs/interfaces.md): both layers save after the same
# ticks (every episode end, which they read off the perception's episode clock, and every
# checkpoint_ticks) with this launch's run id in the files, keeping the checkpoint before
# it as *.prev; on resume each loads the newest checkpoint both files hold, and a pair
# without one is set aside (*.mismatch-<time>) and refused unless start_fresh:=true.
run_id="$(date -u +%Y%m%dT%H%M%SZ)-$$"
knowledge=(-p "run_id:=$run_id" -p "episode_clock:=robot.episode_time_s"
  -p "knowledge_set:=[$out/state/amaf.json, $out/state/strategy.json]")
start amaf "$bin/eslas_amaf_ctf" "${common[@]}" -p "seed:=$((seed * 7919 + 2))" -p "skills:=$skills" \
  "${amaf_hint[@]}" -p "persistence.path:=$out/state/amaf.json" "${knowledge[@]}"
start strategy "$bin/eslas_strategy" "${common[@]}" -p "seed:=$((seed * 104729 + 1))" \
  -p "train_offer:=$train_offer" -p "state_file:=$out/state/strategy.json" "${knowledge[@]}"
start motivation "$bin/eslas_motivation" "${common[@]}"
start sim "$bin/eslas_sim" "${common[@]}" -p "seed:=$seed" -p "real_time_factor:=$rtf"

# Supervision: the monitor ends the run (N pushes, or a stall it names); a node that
# exits before it ends the run too.
failed() { # failed NAME WHY: name the node, show its log's end, stop the set, exit 1
  echo "ctf.sh: $1 $2; stopping the set" >&2
  echo "ctf.sh: last lines of $logs/$1.log:" >&2
  tail -n 12 "$logs/$1.log" 2>/dev/null | sed 's/^/  | /' >&2
  stop_monitor
  stop_all USR1
  merge_drops
  exit 1
}
status=0
while :; do
  if ! kill -0 "$monitor" 2>/dev/null; then
    wait "$monitor" || status=$?
    break
  fi
  for i in "${!pids[@]}"; do
    if ! kill -0 "${pids[$i]}" 2>/dev/null; then
      code=0
      wait "${pids[$i]}" 2>/dev/null || code=$?
      failed "${names[$i]}" "exited (code $code) before the run ended"
    fi
  done
  sleep 0.2
done
if [ "$status" != 0 ] && [ -e "$run/stalled" ]; then
  who=$(head -n 1 "$run/stalled"); who=${who#eslas_}
  failed "$who" "stopped answering ($(sed -n 2p "$run/stalled"))"
fi
stop_all
merge_drops
trap - INT TERM
exit "$status"
