#!/usr/bin/env bash
# chaos.sh: the reliability probes of issue #31 against the main job (launch_scripts/ctf.sh,
# lockstep), each in its own results folder under OUT, and a table (probe, expected, seen).
#
#   launch_scripts/chaos.sh [--out DIR] [--pushes N] [--seed S] [--bin-dir DIR] [--no-build]
#
#   --out DIR      where the probes' folders go (default results/chaos-<date>)
#   --pushes N     pushes of the undisturbed and hostile runs (default 3)
#   --seed S       seed (default 3)
#   --bin-dir DIR  the node binaries (default target/release; built unless --no-build)
#
# Probes:
#   hostile        a Cyclone DDS peer (nodes/experiment/tests/python/chaos_peer.py) sends
#                  malformed, future-tick, forged current-tick and flood messages on every
#                  tick topic: the run finishes, its push times equal the undisturbed run's,
#                  every node counts what it dropped
#   kill-<node>    kill -9 of eslas_amaf / eslas_strategy / eslas_motivation / eslas_sim
#                  mid-run: ctf.sh names it and exits 1; seconds from kill to exit
#   stop-strategy  SIGSTOP of eslas_strategy (alive, not answering): ctf.sh names it
#   resume         a run resumed into the folder of a killed one: its results go beside
#                  (run-2), the earlier ones stay; both layers load the same checkpoint;
#                  sim seconds of learning lost at the kill (the layers save at every
#                  episode end and every 300 ticks; the old rule, every 300 ticks only,
#                  beside it)
#   mismatch       amaf.json of one run, strategy.json of another: both set aside as
#                  *.mismatch-<time>, the nodes refuse to start, ctf.sh exits 1
#   mismatch-fresh the same with start_fresh:=true: both layers learn from scratch, exit 0
#   corrupt-amaf, corrupt-strategy
#                  a truncated knowledge file: set aside as *.corrupt-<time>, the node
#                  refuses to start, ctf.sh exits 1
#   free-running   kill -9 of eslas_strategy in a free-running run (real time, 10 s
#                  episodes), then the set restarted into the same folder: both layers
#                  resume from their saved knowledge; sim seconds of learning lost
#
# Every DDS process runs in a private network namespace (ctf.sh --isolated). Needs the
# Python peer of launch_scripts/setup_venv.sh (ESLAS_PYTHON or .venv/bin/python).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
out="" pushes=3 seed=3 bin="$root/target/release" build=1
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=${2:?}; shift 2 ;;
    --pushes) pushes=${2:?}; shift 2 ;;
    --seed) seed=${2:?}; shift 2 ;;
    --bin-dir) bin=${2:?}; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,37p' "$0"; exit 0 ;;
    *) echo "chaos.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$out" ] || out="results/chaos-$(date +%Y%m%d-%H%M%S)"
mkdir -p "$out"
out=$(cd "$out" && pwd)
only_lo() { [ -z "$(ip -o link show 2>/dev/null | awk -F': ' '$2 != "lo" {print $2}')" ]; }
if ! only_lo; then
  # Build outside (crates may need the network), then run everything (the node sets and
  # the Python peer) inside one private network namespace holding only loopback.
  if [ "$build" = 1 ]; then
    cargo build --release -q -p eslas_sim -p eslas_motivation -p eslas_strategy -p eslas_ctf -p eslas_experiment --bins
  fi
  as_root=()
  [ "$(id -u)" = 0 ] || as_root=(--map-root-user)
  exec unshare --net "${as_root[@]}" -- bash -c '
    ip link set lo up
    ip link set lo multicast on
    ip route add 224.0.0.0/4 dev lo 2>/dev/null || true
    exec "$@"' chaos "$0" --out "$out" --pushes "$pushes" --seed "$seed" --bin-dir "$bin" --no-build
fi
py=${ESLAS_PYTHON:-$root/.venv/bin/python}
"$py" -c 'import cyclonedds.domain' 2>/dev/null || { echo "chaos.sh: no python with cyclonedds at $py (launch_scripts/setup_venv.sh)" >&2; exit 1; }

# ctf.sh of the probes: lockstep, no recording, a 40 s episode timeout (short pushes)
ctf() { bash "$root/launch_scripts/ctf.sh" --no-build --bin-dir "$bin" --no-record \
  --seed "$seed" --set episode_timeout_s:=40.0 "$@"; }
rows=()
row() { rows+=("$1|$2|$3"); printf 'chaos.sh: %-16s expected: %s\n                  seen: %s\n' "$1" "$2" "$3" >&2; }
push_times() { tail -n +2 "$1/pushes.csv" 2>/dev/null | awk -F, -v h="$(head -1 "$1/pushes.csv" 2>/dev/null)" '
  BEGIN { n = split(h, c, ","); for (i = 1; i <= n; i++) if (c[i] == "push_time_s") col = i }
  { printf "%s ", $col }'; }

# 1. undisturbed and hostile runs of the same seed
ctf --pushes "$pushes" --out "$out/undisturbed" > "$out/undisturbed.out" 2>&1 || true
base=$(push_times "$out/undisturbed")
export ROS_DOMAIN_ID=21
"$py" "$root/nodes/experiment/tests/python/chaos_peer.py" --domain 21 --after 30 > "$out/hostile.peer.json" &
peer=$!
code=0
ctf --pushes "$pushes" --out "$out/hostile" > "$out/hostile.out" 2>&1 || code=$?
echo "$code" > "$out/hostile.status"
wait "$peer" || true
unset ROS_DOMAIN_ID
seen_status=$(cat "$out/hostile.status" 2>/dev/null || echo "?")
hostile=$(push_times "$out/hostile")
sent=$("$py" -c 'import json,sys; d=json.load(open(sys.argv[1]))["sent"]; print(sum(sum(v.values()) for v in d.values()))' "$out/hostile.peer.json" 2>/dev/null || echo "?")
dropped=$("$py" -c 'import json,sys; d=json.load(open(sys.argv[1])).get("dropped",{}); print(", ".join(n.strip("/") + " " + str(v["total"]) for n, v in sorted(d.items())))' "$out/hostile/summary.json" 2>/dev/null || echo "?")
catalog=$("$py" -c 'import json,sys; d=json.load(open(sys.argv[1])).get("dropped",{}); t=[v for n, v in d.items() if n.endswith("eslas_strategy")]; print(t[0]["topics"].get("skill_catalog",{}).get("foreign_writer",0) if t else "?")' "$out/hostile/summary.json" 2>/dev/null || echo "?")
same=no; [ -n "$base" ] && [ "$base" = "$hostile" ] && same=yes
# every motor effort of the run (the monitor's digest of motor_effort): the same trajectory
digest=no; cmp -s "$out/undisturbed/effort_digest.json" "$out/hostile/effort_digest.json" && digest=yes
efforts=$(grep -o '"efforts": [0-9]*' "$out/hostile/effort_digest.json" 2>/dev/null | grep -o "[0-9]*$" || echo "?")
row hostile "exit 0, $pushes pushes, push times and every motor effort = undisturbed, drops counted (a forged skill_catalog too)" \
  "exit $seen_status; push times [$hostile] vs [$base]: equal=$same; effort digest of $efforts efforts equal: $digest; sent $sent; dropped and counted: $dropped; forged skill_catalog dropped by the strategy: $catalog"

# The checkpoint a knowledge file holds: "tick" of its "checkpoint" field ("-" if none).
ckpt_tick() { "$py" -c 'import json,sys
try: print(json.load(open(sys.argv[1])).get("checkpoint",{}).get("tick","-"))
except Exception: print("-")' "$1"; }
# The tick the set stalled at after a kill: the sim's last tick, else (the sim killed) the
# last tick a surviving layer answered.
sim_tick() { local t
  t=$(grep -o "shutting down at tick [0-9]*" "$1/logs/sim.log" 2>/dev/null | grep -o "[0-9]*$" || true)
  [ -n "$t" ] || t=$(grep -ho "without the last save at tick [0-9]*" "$1/logs/"*.log 2>/dev/null | grep -o "[0-9]*$" | sort -n | tail -1 || true)
  echo "${t:-0}"; }
# sim seconds (dt 0.1 s) of N ticks
secs() { echo "scale=1; $1 / 10" | bc; }
# what the old rule (a checkpoint every 300 ticks only) would have lost at tick K
old_rule() { secs $(( ($1 + 1) % 300 )); }

# 2. kill -9 / SIGSTOP of each node mid-run
probe_kill() { # probe_kill NAME BINARY SIGNAL
  local name=$1 binary=$2 sig=$3 dir="$out/$1"
  rm -rf "$dir"
  ctf --pushes 200 --out "$dir" > "$dir.out" 2>&1 &
  local job=$! pid="" t0 t1 code=0
  for _ in $(seq 1 100); do
    pid=$(pgrep -f "$binary .*--ros-args.*$dir/" | head -1 || true)
    [ -n "$pid" ] && break; sleep 0.1
  done
  sleep 6
  t0=$(date +%s.%N)
  [ -n "$pid" ] && kill "-$sig" "$pid"
  wait "$job" || code=$?
  t1=$(date +%s.%N)
  local said; said=$(grep -o "ctf.sh: [a-z]* \(exited\|stopped answering\)[^;]*" "$dir.out" | head -1)
  printf '%s|%s\n' "$code" "$(echo "$t1 - $t0" | bc)" > "$dir.kill"
  # learning lost: from the checkpoint of the layers' files (the same tick in both) to the
  # tick the set stalled at
  local k a st lost=""
  k=$(sim_tick "$dir"); a=$(ckpt_tick "$dir/state/amaf.json"); st=$(ckpt_tick "$dir/state/strategy.json")
  if [ "$a" != "-" ]; then
    lost="; checkpoints: amaf tick $a, strategy tick $st; killed at tick $k: $(secs $((k - a))) sim s of learning lost (every 300 ticks only: $(old_rule "$k"))"
  fi
  row "$name" "ctf.sh names the node, exits 1 within 10 s" \
    "exit $code after $(printf '%.1f' "$(echo "$t1 - $t0" | bc)") s; \"${said:-nothing}\"$lost"
}
probe_kill kill-amaf eslas_amaf_ctf KILL
probe_kill kill-strategy eslas_strategy KILL
probe_kill kill-motivation eslas_motivation KILL
probe_kill kill-sim eslas_sim KILL
probe_kill stop-strategy eslas_strategy STOP

# 3. resume into the folder of the killed strategy run: results beside, learning lost
dir="$out/kill-strategy"
killed_tick=$(sim_tick "$dir")
ctf --pushes 2 --out "$dir" > "$dir.resume.out" 2>&1 || true
kept=no; [ -e "$dir/summary.json" ] && [ -e "$dir/run-2/pushes.csv" ] && kept=yes
restored=$(grep -l "knowledge restored" "$dir/run-2/logs/strategy.log" "$dir/run-2/logs/amaf.log" 2>/dev/null | wc -l)
from_tick() { grep -o "knowledge restored from .* tick [0-9]*" "$1" 2>/dev/null | grep -o "[0-9]*$" || echo "-"; }
rs=$(from_tick "$dir/run-2/logs/strategy.log"); ra=$(from_tick "$dir/run-2/logs/amaf.log")
lost="?"; [ "$rs" != "-" ] && lost=$(secs $((killed_tick - rs)))
row resume "resumes from state/ (both layers, the same checkpoint), results in run-2 beside the first run's; lost <= since the last episode end" \
  "results beside: $kept; layers restored: $restored of 2 (strategy from tick $rs, amaf from tick $ra); killed at tick $killed_tick: $lost sim s of learning lost (every 300 ticks only: $(old_rule "$killed_tick"))"

# 3b. a mismatched pair: amaf.json of the kill-amaf run, strategy.json of the kill-motivation run
probe_mismatch() { # probe_mismatch NAME [--set start_fresh:=true]
  local name=$1 dir="$out/$1" code=0; shift
  rm -rf "$dir"; mkdir -p "$dir/state"
  cp "$out/kill-amaf/state/amaf.json" "$dir/state/" 2>/dev/null || true
  cp "$out/kill-motivation/state/strategy.json" "$dir/state/" 2>/dev/null || true
  ctf --pushes 1 --out "$dir" "$@" > "$dir.out" 2>&1 || code=$?
  local aside; aside=$(ls "$dir/state" | grep -c mismatch || true)
  if [ $# -eq 0 ]; then
    row "$name" "both files set aside as *.mismatch-<time>, the nodes refuse to start, exit 1" \
      "exit $code; set aside: $aside file(s) ($(ls "$dir/state" | grep mismatch | tr '\n' ' ')); $(grep -ho "not a matched pair[^;]*" "$dir/logs/"*.log | head -1)"
  else
    row "$name" "both set aside, both layers learn from scratch, exit 0" \
      "exit $code; set aside: $aside file(s); start_fresh in $(grep -l "start_fresh: learning from scratch" "$dir/logs/"*.log 2>/dev/null | wc -l) of 2 layers; pushes: $(tail -n +2 "$dir/pushes.csv" 2>/dev/null | wc -l)"
  fi
}
probe_mismatch mismatch
probe_mismatch mismatch-fresh --set start_fresh:=true

# 4. corrupt knowledge files
probe_corrupt() { # probe_corrupt NAME FILE
  local name=$1 file=$2 dir="$out/$1" code=0
  rm -rf "$dir"; mkdir -p "$dir/state"
  cp "$out/kill-amaf/state/"*.json "$dir/state/" 2>/dev/null || true
  [ -s "$dir/state/$file" ] || echo '{"format":' > "$dir/state/$file"
  head -c 200 "$dir/state/$file" > "$dir/state/$file.tmp" && mv "$dir/state/$file.tmp" "$dir/state/$file"
  ctf --pushes 200 --out "$dir" > "$dir.out" 2>&1 || code=$?
  local aside; aside=$(ls "$dir/state" | grep "corrupt\|mismatch" | tr '\n' ' ' || true)
  row "$name" "set aside as *.corrupt-<time> (the other layer's, no longer a pair, as *.mismatch-<time>), the nodes refuse to start, exit 1" \
    "exit $code; set aside: ${aside:-none}; refusing: $(grep -l "refusing to start" "$dir/logs/"*.log 2>/dev/null | xargs -n1 basename 2>/dev/null | tr '\n' ' ')"
}
probe_corrupt corrupt-amaf amaf.json
probe_corrupt corrupt-strategy strategy.json

# 5. free-running: kill -9 of the strategy, then the set restarted into the same folder
dir="$out/free-running"
rm -rf "$dir"
ctf --realtime --pushes 200 --set episode_timeout_s:=10.0 --out "$dir" > "$dir.out" 2>&1 &
job=$! pid=""
for _ in $(seq 1 100); do
  pid=$(pgrep -f "eslas_strategy .*--ros-args.*$dir/" | head -1 || true)
  [ -n "$pid" ] && break; sleep 0.1
done
sleep 25
[ -n "$pid" ] && kill -KILL "$pid"
code=0; wait "$job" || code=$?
killed_tick=$(sim_tick "$dir")
fs=$(ckpt_tick "$dir/state/strategy.json"); fa=$(ckpt_tick "$dir/state/amaf.json")
ctf --realtime --pushes 1 --set episode_timeout_s:=10.0 --out "$dir" > "$dir.resume.out" 2>&1 || true
restored=$(grep -l "knowledge restored" "$dir/run-2/logs/strategy.log" "$dir/run-2/logs/amaf.log" 2>/dev/null | wc -l)
rs=$(from_tick "$dir/run-2/logs/strategy.log")
lost="?"; [ "$fs" != "-" ] && lost=$(secs $((killed_tick - fs)))
row free-running "kill -9 of the strategy free-running: exit 1; the restarted set resumes from the saved knowledge (both layers)" \
  "exit $code; files: strategy tick $fs, amaf tick $fa; restarted: layers restored $restored of 2 (strategy from tick $rs); sim at tick <= $killed_tick at the kill: <= $lost sim s of the strategy's learning lost; pushes after the restart: $(tail -n +2 "$dir/run-2/pushes.csv" 2>/dev/null | wc -l)"

echo
printf '| %s | %s | %s |\n' probe expected seen
printf '|---|---|---|\n'
for r in "${rows[@]}"; do IFS='|' read -r a b c <<< "$r"; printf '| %s | %s | %s |\n' "$a" "$b" "$c"; done
