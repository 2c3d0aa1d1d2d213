#!/usr/bin/env bash
# setup_venv.sh: creates .venv at the repository root with the pinned Python peers used by
# the interop tests (an independent DDS stack, an independent .msg/CDR implementation and an
# independent MCAP reader with ROS 2 schema decoding),
# when they are missing. Prints the venv's python path on stdout.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/.venv"
py="$venv/bin/python"
want_cyclonedds="11.0.1"
want_rosbags="0.11.9"
want_mcap="1.6.0"
want_mcap_ros2="0.6.0"
if [ ! -x "$py" ]; then
  python3 -m venv "$venv" >&2
fi
if ! "$py" - <<PYEOF >/dev/null 2>&1
import importlib.metadata as m
assert m.version("cyclonedds") == "$want_cyclonedds"
assert m.version("rosbags") == "$want_rosbags"
assert m.version("mcap") == "$want_mcap"
assert m.version("mcap-ros2-support") == "$want_mcap_ros2"
PYEOF
then
  "$py" -m pip install --quiet --disable-pip-version-check \
    "cyclonedds==$want_cyclonedds" "rosbags==$want_rosbags" \
    "mcap==$want_mcap" "mcap-ros2-support==$want_mcap_ros2" >&2
fi
echo "$py"
