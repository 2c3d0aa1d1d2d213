#!/usr/bin/env bash
# bench_dds.sh: the DDS lockstep benchmark (issue 7's speed targets). Builds the node set in
# release, runs the main job (launch_scripts/ctf.sh: eslas_sim, eslas_motivation,
# eslas_strategy, eslas_amaf (binary eslas_amaf_ctf) over DDS in lockstep, plus eslas_monitor) in a private network
# namespace for a fixed number of pushes, then runs the same seed and pushes in one process
# (eslas_experiment, the in-process loop of docs/ARCHITECTURE.md) and prints:
#   - per-tick round trip over DDS (eslas_sim: Perception k published -> MotorEffort k
#     received, the whole chain sim -> motivation -> strategy -> amaf -> sim), p50/p90/p99/max;
#   - the sim's own span per tick (step + publishing the tick's messages);
#   - the four-process lockstep real-time factor and ticks/s (target >= 200x at dt 0.1 s);
#   - CPU seconds per tick of every process (user + sys, whole run, all threads);
#   - the in-process rate on the same cores (sim/wall).
#
#   launch_scripts/bench_dds.sh [--pushes N] [--seed S] [--warmup T] [--record]
#                               [--no-build] [--bin-dir DIR] [--replace NODE=PATH]...
#                               [--sim-set K:=V]... [--no-in-process] [--keep]
#
#   --pushes N        pushes of the DDS run and of the in-process run (default 2)
#   --seed S          seed (default 1)
#   --warmup T        first ticks left out of the DDS figures (default 200)
#   --record          let the monitor record MCAP, as the main job does (default: off, so
#                     the figures are the chain's own)
#   --no-build        use the binaries as built (--bin-dir, default target/release)
#   --replace N=P     run the binary P instead of node N (e.g. eslas_amaf_ctf=/tmp/peer), to
#                     measure the chain with a stand-in; repeatable
#   --sim-set K:=V    one more parameter for eslas_sim only (e.g. aux_period_ticks:=10)
#   --no-in-process   skip the in-process comparison
#   --keep            keep the temporary folder (logs, stats) and print its path
#
# The statistics come from eslas_sim's `lockstep_stats_file` (the round trip per tick and
# its parts; method and figures: docs/lab/2026-12-14-dds-lockstep-benchmark.md). CPU times come from a wrapper around each binary (wait4 rusage).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

pushes=2 seed=1 warmup=200 record=0 build=1 bin="" inproc=1 keep=0
declare -A replace=()
sim_set=()
while [ $# -gt 0 ]; do
  case "$1" in
    --pushes) pushes=${2:?--pushes needs a number}; shift 2 ;;
    --seed) seed=${2:?--seed needs a number}; shift 2 ;;
    --warmup) warmup=${2:?--warmup needs a number}; shift 2 ;;
    --record) record=1; shift ;;
    --no-build) build=0; shift ;;
    --bin-dir) bin=${2:?--bin-dir needs a folder}; shift 2 ;;
    --replace) r=${2:?--replace needs NODE=PATH}; replace[${r%%=*}]=${r#*=}; shift 2 ;;
    --sim-set) sim_set+=("${2:?--sim-set needs K:=V}"); shift 2 ;;
    --no-in-process) inproc=0; shift ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n '2,28p' "$0"; exit 0 ;;
    *) echo "bench_dds.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for v in "$pushes" "$seed" "$warmup"; do
  case "$v" in ''|*[!0-9]*) echo "bench_dds.sh: --pushes, --seed and --warmup take whole numbers, got '$v'" >&2; exit 2 ;; esac
done

if [ "$build" = 1 ]; then
  echo "bench_dds.sh: building the node set in release" >&2
  cargo build --release -q -p eslas_sim -p eslas_motivation -p eslas_strategy -p eslas_ctf \
    -p eslas_experiment --bins
fi
[ -n "$bin" ] || bin="$root/target/release"
bin=$(cd "$bin" && pwd)
build_kind=release
case "$bin" in */debug|*/debug/) build_kind=debug ;; esac

tmp=$(mktemp -d "${TMPDIR:-/tmp}/bench_dds.XXXXXX")
cleanup() { [ "$keep" = 1 ] && echo "bench_dds.sh: kept $tmp" >&2 || rm -rf "$tmp"; }
trap cleanup EXIT

# Wrappers: each runs the real binary, forwards SIGINT/SIGTERM to it (a bash wrapper could
# not: ctf.sh starts it in the background, where SIGINT is ignored) and, when it has exited,
# writes its CPU time (wait4 rusage: user and sys seconds, all threads) to $tmp/cpu/<name>.
mkdir -p "$tmp/bin" "$tmp/cpu"
for b in eslas_sim eslas_motivation eslas_strategy eslas_amaf_ctf eslas_monitor; do
  real="$bin/$b"
  if [ -n "${replace[$b]:-}" ]; then
    real=$(cd "$(dirname "${replace[$b]}")" && pwd)/$(basename "${replace[$b]}")
    echo "bench_dds.sh: $b replaced by $real" >&2
  fi
  [ -x "$real" ] || { echo "bench_dds.sh: $real is missing (build it, or drop --no-build)" >&2; exit 1; }
  extra=""
  if [ "$b" = eslas_sim ]; then
    extra="'-p', 'lockstep_stats_file:=$tmp/lockstep.json', '-p', 'lockstep_stats_warmup_ticks:=$warmup'"
    for kv in "${sim_set[@]}"; do extra="$extra, '-p', '$kv'"; done
  fi
  cat >"$tmp/bin/$b" <<EOF
#!/usr/bin/env python3
import os, signal, subprocess, sys
child = subprocess.Popen(["$real"] + sys.argv[1:] + [$extra])
def forward(sig, _frame):
    try:
        child.send_signal(sig)
    except OSError:
        pass
signal.signal(signal.SIGINT, forward)
signal.signal(signal.SIGTERM, forward)
_, status, usage = os.wait4(child.pid, 0)
with open("$tmp/cpu/$b", "w") as f:
    f.write(f"{usage.ru_utime} {usage.ru_stime} {usage.ru_maxrss}\\n")
sys.exit(os.waitstatus_to_exitcode(status))
EOF
  chmod +x "$tmp/bin/$b"
done

rec=(--no-record)
[ "$record" = 1 ] && rec=()
echo "bench_dds.sh: DDS lockstep run: $pushes push(es), seed $seed, $build_kind binaries from $bin" >&2
load0=$(cut -d' ' -f1-3 /proc/loadavg)
t0=$(date +%s.%N)
"$root/launch_scripts/ctf.sh" --isolated --no-build --bin-dir "$tmp/bin" --pushes "$pushes" \
  --seed "$seed" --out "$tmp/ctf" "${rec[@]}" >"$tmp/ctf.out" 2>"$tmp/ctf.err" || {
  echo "bench_dds.sh: ctf.sh failed; last lines of its logs:" >&2
  tail -n 5 "$tmp/ctf.err" "$tmp"/ctf/logs/*.log >&2 || true
  keep=1
  exit 1
}
t1=$(date +%s.%N)
load1=$(cut -d' ' -f1-3 /proc/loadavg)
[ -s "$tmp/lockstep.json" ] || { echo "bench_dds.sh: eslas_sim wrote no statistics" >&2; tail -n 5 "$tmp/ctf/logs/sim.log" >&2; keep=1; exit 1; }

inproc_line="(skipped)"
if [ "$inproc" = 1 ]; then
  echo "bench_dds.sh: in-process run: $pushes push(es), seed $seed, 1 thread" >&2
  # In-process, no DDS; run isolated anyway so that nothing can reach the network.
  # The CPU time (wait4 rusage) goes to $tmp/cpu/in_process.
  /work/shared/bin/isolated python3 -c '
import os, subprocess, sys
child = subprocess.Popen(sys.argv[2:])
_, status, usage = os.wait4(child.pid, 0)
open(sys.argv[1], "w").write(f"{usage.ru_utime} {usage.ru_stime} {usage.ru_maxrss}\n")
sys.exit(os.waitstatus_to_exitcode(status))' "$tmp/cpu/in_process" \
    "$bin/eslas_experiment" --condition learning --experiments 1 --pushes "$pushes" --seed "$seed" \
    --jobs 1 --quiet --out "$tmp/inproc" >"$tmp/inproc.out"
  inproc_line=$(sed -n 1p "$tmp/inproc.out")
fi

python3 - "$tmp" "$pushes" "$seed" "$t0" "$t1" "$inproc_line" "$record" "$load0" "$load1" "${sim_set[*]:-}" <<'EOF'
import json, os, re, sys
tmp, pushes, seed, t0, t1, inproc, record, load0, load1, sim_set = sys.argv[1:]
s = json.load(open(os.path.join(tmp, "lockstep.json")))
def cpu(name):
    try:
        user, sys_, _rss = open(os.path.join(tmp, "cpu", name)).read().split()
    except (OSError, ValueError):
        return float("nan")
    return float(user) + float(sys_)
rt, st = s["round_trip"], s["sim_step"]
ticks = s["ticks_total"]
print("DDS lockstep benchmark (launch_scripts/bench_dds.sh)")
print(f"  machine: {os.cpu_count()} cores ({s['machine_cores']} available to eslas_sim), "
      f"load average (1/5/15 min) {load0} before the DDS run, {load1} after; "
      f"{s['build']} build; MCAP recording {'on' if record == '1' else 'off'}"
      + (f"; eslas_sim {sim_set}" if sim_set else ""))
print(f"  run: ctf.sh --isolated, learning, seed {seed}, {pushes} push(es): {ticks} ticks, "
      f"first {s['warmup_ticks']} excluded (discovery, warm-up), {s['ticks_measured']} measured; "
      f"{float(t1) - float(t0):.1f} s wall for the whole job (start-up and shutdown included)")
print(f"  round trip per tick over DDS (Perception k published -> MotorEffort k received, "
      f"sim -> motivation -> strategy -> amaf -> sim):")
print(f"    p50 {rt['p50_us']} us, p90 {rt['p90_us']} us, p99 {rt['p99_us']} us, "
      f"max {rt['max_us']} us, mean {rt['mean_us']:.0f} us")
print(f"  sim span per tick (MotorEffort k received -> Perception k+1 published: step, events, /clock):")
print(f"    p50 {st['p50_us']} us, p99 {st['p99_us']} us, mean {st['mean_us']:.0f} us")
target = 200.0
ok = "MET" if s["real_time_factor"] >= target else "MISSED"
print(f"  four-process lockstep: {s['ticks_per_s']:.0f} ticks/s = real-time factor "
      f"{s['real_time_factor']:.1f}x at dt {s['dt_s']} s (target >= {target:.0f}x: {ok}); "
      f"with warm-up {s['real_time_factor_with_warmup']:.1f}x")
print("  CPU per tick (user + sys over the whole run / all ticks, all threads of the process):")
total = 0.0
for n in ["eslas_sim", "eslas_motivation", "eslas_strategy", "eslas_amaf_ctf", "eslas_monitor"]:
    c = cpu(n)
    total += c
    print(f"    {n:18s} {c:7.2f} s  {1e6 * c / max(ticks, 1):7.0f} us/tick")
print(f"    {'all':18s} {total:7.2f} s  {1e6 * total / max(ticks, 1):7.0f} us/tick")
print(f"  in-process (eslas_experiment --experiments 1 --pushes {pushes} --seed {seed} --jobs 1): {inproc}")
m = re.search(r"sim (\d+) s in ([\d.]+) s wall", inproc)
if m and float(m.group(2)) > 0:
    sim_s, wall_s = float(m.group(1)), float(m.group(2))
    us = 1e6 * wall_s / (sim_s / s["dt_s"])
    c = cpu("in_process")
    print(f"    = {sim_s / wall_s:.0f}x, {us:.0f} us of wall time per tick in one thread; CPU "
          f"{c:.2f} s = {1e6 * c / (sim_s / s['dt_s']):.0f} us/tick (includes writing its PNG figures)")
EOF
