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
#                  (run-2), the earlier ones stay; sim seconds of learning lost at the kill
#   corrupt-amaf, corrupt-strategy
#                  a truncated knowledge file: set aside as *.corrupt-<time>, the node
#                  refuses to start, ctf.sh exits 1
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
    -h|--help) sed -n '2,27p' "$0"; exit 0 ;;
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
same=no; [ -n "$base" ] && [ "$base" = "$hostile" ] && same=yes
row hostile "exit 0, $pushes pushes, push times = undisturbed, drops counted" \
  "exit $seen_status; push times [$hostile] vs [$base]: equal=$same; sent $sent; dropped and counted: $dropped"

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
  row "$name" "ctf.sh names the node, exits 1 within 10 s" \
    "exit $code after $(printf '%.1f' "$(echo "$t1 - $t0" | bc)") s; \"${said:-nothing}\""
}
probe_kill kill-amaf eslas_amaf_ctf KILL
probe_kill kill-strategy eslas_strategy KILL
probe_kill kill-motivation eslas_motivation KILL
probe_kill kill-sim eslas_sim KILL
probe_kill stop-strategy eslas_strategy STOP

# 3. resume into the folder of the killed strategy run: results beside, learning lost
dir="$out/kill-strategy"
ctf --pushes 2 --out "$dir" > "$dir.resume.out" 2>&1 || true
kept=no; [ -e "$dir/summary.json" ] && [ -e "$dir/run-2/pushes.csv" ] && kept=yes
# The set stalls at the kill: the sim's shutdown tick is the tick of the kill.
killed_tick=$(grep -o "shutting down at tick [0-9]*" "$dir/logs/sim.log" | grep -o "[0-9]*$" || echo 0)
restored=$(grep -l "restored" "$dir/run-2/logs/strategy.log" "$dir/run-2/logs/amaf.log" 2>/dev/null | wc -l)
# checkpoints every checkpoint_ticks = 300 ticks (30 sim s at dt 0.1 s): what was learnt
# after the last one before the kill is lost
lost=$(( (killed_tick + 1) % 300 ))
row resume "resumes from state/ (both layers), results in run-2 beside the first run's; < 30 sim s lost" \
  "results beside: $kept; layers restored: $restored of 2; killed at tick $killed_tick, last checkpoint after tick $(( killed_tick - lost )): $(echo "scale=1; $lost / 10" | bc) sim s of learning lost"

# 4. corrupt knowledge files
probe_corrupt() { # probe_corrupt NAME FILE
  local name=$1 file=$2 dir="$out/$1" code=0
  rm -rf "$dir"; mkdir -p "$dir/state"
  cp "$out/kill-amaf/state/"*.json "$dir/state/" 2>/dev/null || true
  [ -s "$dir/state/$file" ] || echo '{"format":' > "$dir/state/$file"
  head -c 200 "$dir/state/$file" > "$dir/state/$file.tmp" && mv "$dir/state/$file.tmp" "$dir/state/$file"
  ctf --pushes 200 --out "$dir" > "$dir.out" 2>&1 || code=$?
  local aside; aside=$(ls "$dir/state" | grep corrupt || true)
  row "$name" "set aside as *.corrupt-<time>, node refuses to start, exit 1" \
    "exit $code; set aside: ${aside:-none}; $(grep -o "refusing to start[^(]*" "$dir/logs/"*.log | head -1 | sed 's/.*://')"
}
probe_corrupt corrupt-amaf amaf.json
probe_corrupt corrupt-strategy strategy.json

echo
printf '| %s | %s | %s |\n' probe expected seen
printf '|---|---|---|\n'
for r in "${rows[@]}"; do IFS='|' read -r a b c <<< "$r"; printf '| %s | %s | %s |\n' "$a" "$b" "$c"; done
