#!/usr/bin/env bash
# setup_venv.sh: creates .venv at the repository root with the pinned Python peers used by
# the interop tests (an independent DDS stack and an independent .msg/CDR implementation),
# when they are missing. Prints the venv's python path on stdout.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv="$root/.venv"
py="$venv/bin/python"
want_cyclonedds="11.0.1"
want_rosbags="0.11.9"
if [ ! -x "$py" ]; then
  python3 -m venv "$venv" >&2
fi
if ! "$py" - <<PYEOF >/dev/null 2>&1
import importlib.metadata as m
assert m.version("cyclonedds") == "$want_cyclonedds"
assert m.version("rosbags") == "$want_rosbags"
PYEOF
then
  "$py" -m pip install --quiet --disable-pip-version-check \
    "cyclonedds==$want_cyclonedds" "rosbags==$want_rosbags" >&2
fi
echo "$py"
