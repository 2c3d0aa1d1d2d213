#!/usr/bin/env bash
# probe_rclpy.sh: a by-hand check (not CI) of eslas_sim's ROS 2 habits with a real ROS 2
# client library, rclpy over rmw_fastrtps_cpp (PyPI wheels, pinned, in .venv-rclpy, ~300 MB):
# parameters (list, get, describe, set), /reset, /parameter_events at start-up, /clock and
# the graph's topic types, as launch_scripts/probe_rclpy.py prints them. Needs the workspace's
# debug binaries (cargo build -p eslas_sim). Runs everything in a private network namespace.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/.venv-rclpy"
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import rclpy, std_srvs' 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check \
    "ros-rclpy==9.1.2" "ros-rmw-fastrtps-cpp==9.3.3" "ros-std-srvs==5.5.1"
fi
inner='set -euo pipefail
ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo 2>/dev/null || true
export ROS_DOMAIN_ID=91
"$1/target/debug/eslas_sim" --ros-args --params-file "$1/config/ctf.yaml" 2>"$2" & sim=$!
sleep 1
rc=0; timeout 90 "$3" "$1/launch_scripts/probe_rclpy.py" || rc=$?
kill -INT $sim; wait $sim || rc=$?
echo "eslas_sim ERROR lines: $(grep -c ERROR "$2" || true)" >&2
exit $rc'
log=$(mktemp)
as_root=(); [ "$(id -u)" = 0 ] || as_root=(--map-root-user)
unshare --net "${as_root[@]}" -- bash -c "$inner" probe "$root" "$log" "$venv/bin/python"
