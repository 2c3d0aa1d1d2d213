"""The node processes of the interop peers in this folder (interop_*.py).

The peers are run as scripts (`python sim_bridge/tests/interop_*.py ...`, see
sim_bridge/tests/interop.rs), so this folder is on their sys.path and they import this
module by name.
"""

import contextlib
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "nodes", "runtime", "tests", "python"))
from ros_idl import fail  # noqa: E402


@contextlib.contextmanager
def running(*cmds):
    """Starts a node process for each argument list of `cmds` (its output goes to this
    process's stderr) and yields the list of them; when the block ends, however it ends,
    terminates them all and kills one that has not exited 5 s later."""
    procs = [subprocess.Popen(cmd, stdout=sys.stderr, stderr=sys.stderr) for cmd in cmds]
    try:
        yield procs
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()


def check_running(procs):
    """Fails (naming the binary and its exit code) when one of `procs` has exited."""
    for p in procs:
        if p.poll() is not None:
            fail(f"{p.args[0]} exited with {p.returncode}")
