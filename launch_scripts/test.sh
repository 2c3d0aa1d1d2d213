#!/usr/bin/env bash
# test.sh [CARGO TEST ARGS...]: the project's test command (README, CI).
#
#   1. installs what a fresh Debian machine with only Rust and Python lacks (iproute2 for
#      `ip`, util-linux for `unshare`, python3-venv), through apt-get, when missing;
#   2. makes the Python venv of the interop peers (launch_scripts/setup_venv.sh: pinned
#      cyclonedds and rosbags) and exports its python as ESLAS_PYTHON;
#   3. checks formatting (cargo fmt --check) and lints (clippy, -D warnings, on every target
#      of the workspace crates, run by the test build of step 4) unless ESLAS_SKIP_LINT=1;
#   4. builds the tests (network allowed, for crates), then runs `cargo test` (default
#      `--workspace`, or the given arguments, e.g. `-p eslas_runtime`) inside a private
#      network namespace made here (`unshare --net`, plus `--map-root-user` when not root)
#      holding only loopback with multicast routed to it, so no DDS packet leaves the machine.
#      Where namespaces are not permitted it says so and falls back to loopback-only
#      discovery (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, Cyclone DDS restricted to lo).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
log() { echo "test.sh: $*" >&2; }
start=$(date +%s)

# ---- 1. system tools -------------------------------------------------------------------
need=()
command -v ip >/dev/null 2>&1 || need+=(iproute2)
command -v unshare >/dev/null 2>&1 || need+=(util-linux)
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need+=(python3-venv)
if [ "${#need[@]}" -gt 0 ]; then
  log "installing ${need[*]}"
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >&2
  elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >&2
  else
    log "cannot install ${need[*]} (not root, no sudo): install them and rerun"
    exit 1
  fi
fi

# ---- 2. python peers ---------------------------------------------------------------------
ESLAS_PYTHON=$("$root/launch_scripts/setup_venv.sh")
export ESLAS_PYTHON
"$ESLAS_PYTHON" -c 'import cyclonedds.domain, rosbags' || { log "the venv at $ESLAS_PYTHON lacks cyclonedds/rosbags"; exit 1; }
log "python peers: $ESLAS_PYTHON"

# ---- 3. format and lints -----------------------------------------------------------------
if [ "${ESLAS_SKIP_LINT:-0}" != 1 ]; then
  log "cargo fmt --check"
  cargo fmt --all -- --check
  # The lints ride on the test build: clippy-driver (what `cargo clippy` runs) wraps rustc
  # for the workspace's own crates while they are compiled for the tests, with -D warnings
  # as `cargo clippy --all-targets -- -D warnings` passes it. `cargo test --no-run` builds
  # the same targets (libs and bins with and without cfg(test), tests, examples), so the
  # lints are the same, and the separate `cargo check` build of every dependency that
  # `cargo clippy` needs is saved (~150 s of CPU, cargo --timings). ESLAS_SEPARATE_CLIPPY=1,
  # or a toolchain without clippy-driver, runs `cargo clippy` as its own pass instead.
  driver="$(rustc --print sysroot)/bin/clippy-driver"
  if [ "${ESLAS_SEPARATE_CLIPPY:-0}" != 1 ] && [ -x "$driver" ]; then
    log "clippy -D warnings on the workspace crates during the test build ($driver)"
    export RUSTC_WORKSPACE_WRAPPER="$driver"
    export CLIPPY_ARGS="-D__CLIPPY_HACKERY__warnings__CLIPPY_HACKERY__"
  else
    log "cargo clippy --workspace --all-targets -- -D warnings"
    cargo clippy --workspace --all-targets -- -D warnings
  fi
fi

# ---- 4. tests ----------------------------------------------------------------------------
test_args=("$@")
[ "${#test_args[@]}" -gt 0 ] || test_args=(--workspace)
log "building tests: cargo test ${test_args[*]} --no-run"
cargo test "${test_args[@]}" --no-run

inner='set -euo pipefail
ip link set lo up
ip link set lo multicast on
ip route add 224.0.0.0/4 dev lo 2>/dev/null || true
exec "$@"'
only_lo() { [ -z "$(ip -o link show | awk -F': ' '$2 != "lo" {print $2}')" ]; }
as_root=()
[ "$(id -u)" = 0 ] || as_root=(--map-root-user)

status=0
if only_lo; then
  log "already in a private network namespace (only lo)"
  cargo test --offline "${test_args[@]}" || status=$?
elif unshare --net "${as_root[@]}" -- bash -c "$inner" isolated true 2>/dev/null; then
  log "running the tests in a private network namespace"
  unshare --net "${as_root[@]}" -- bash -c "$inner" isolated cargo test --offline "${test_args[@]}" || status=$?
else
  log "network namespaces are not permitted here: falling back to loopback-only discovery"
  log "(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST; Cyclone DDS restricted to lo)"
  export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
  export CYCLONEDDS_URI='<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
  cargo test --offline "${test_args[@]}" || status=$?
fi
log "done in $(( $(date +%s) - start )) s, status $status"
exit "$status"
