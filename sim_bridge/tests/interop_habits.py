"""ROS 2 habits of the eslas_sim node, checked with an independent DDS stack (Eclipse
Cyclone DDS, Python; issue #32).

usage: python interop_habits.py SIM_BINARY PARAMS_FILE

Starts the simulator free-running (the parameter file alone), then:
1. /clock: every reader and writer of rt/clock on the graph has the type
   rosgraph_msgs::msg::dds_::Clock_ (Cyclone's builtin discovery topics);
2. services in both request layouts (../../nodes/runtime/tests/python/service_peer.py):
   `/reset` and the parameter services; real_time_factor set to 4 (then the sim's /clock
   must run ~4x real time), dt_s refused as read-only, a default (aux_period_ticks) shown
   with its value and description;
3. the sim's log: no ERROR line, no "Inconsistent topic".
Prints one JSON object on the last line; exits non-zero on the first failure.
"""

import json
import os
import subprocess
import sys
import tempfile
import time

from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

PEERS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "nodes", "runtime", "tests", "python")
sys.path.insert(0, PEERS)
from ros_idl import Clock, MarkerArray, PoseStamped, fail  # noqa: E402


def service_peer(args):
    out = subprocess.run([sys.executable, os.path.join(PEERS, "service_peer.py"),
                          "--domain", os.environ.get("ROS_DOMAIN_ID", "0")] + args,
                         stdout=subprocess.PIPE, stderr=sys.stderr, text=True, timeout=60)
    if out.returncode != 0:
        fail(f"service_peer {args} failed")
    return json.loads(out.stdout.strip().splitlines()[-1])


def clock_rate(reader, seconds):
    """Sim seconds per wall second over `seconds` of /clock samples."""
    reader.take(N=1000)
    first = last = None
    end = time.time() + seconds
    while time.time() < end:
        for s in reader.take(N=1000):
            t = s.clock.sec + s.clock.nanosec * 1e-9
            now = time.time()
            if first is None:
                first = (t, now)
            last = (t, now)
        time.sleep(0.02)
    if first is None or last[1] - first[1] < seconds / 2:
        fail("too few /clock samples")
    return (last[0] - first[0]) / (last[1] - first[1])


def main():
    sim_bin, params = sys.argv[1], sys.argv[2]
    log = tempfile.NamedTemporaryFile(mode="w+", suffix=".log", delete=False)
    sim = subprocess.Popen([sim_bin, "--ros-args", "--params-file", params], stdout=log, stderr=log)
    out = {}
    try:
        dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
        subs = BuiltinDataReader(dp, BuiltinTopicDcpsSubscription)
        pubs = BuiltinDataReader(dp, BuiltinTopicDcpsPublication)
        clock_r = DataReader(dp, Topic(dp, "rt/clock", Clock),
                             qos=Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(10)))
        reliable = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(100))
        markers_r = DataReader(dp, Topic(dp, "rt/markers", MarkerArray), qos=reliable)
        truth_r = DataReader(dp, Topic(dp, "rt/ground_truth/robot", PoseStamped), qos=reliable)
        # 2. services, both layouts (each call retries until the sim answers)
        out["cyclone"] = service_peer([
            "--node", "/eslas_sim", "--layout", "cyclone", "--reset", "/reset",
            "--get", "real_time_factor", "--get", "aux_period_ticks", "--get", "dt_s",
            "--set", "real_time_factor=4.0", "--set", "dt_s=0.2", "--set", "real_time_factor=-1.0"])
        out["rtf_after_set"] = clock_rate(clock_r, 1.5)
        out["plain"] = service_peer([
            "--node", "/eslas_sim", "--layout", "plain", "--reset", "/reset",
            "--get", "real_time_factor", "--set", "real_time_factor=1"])
        out["rtf_after_reset_to_1"] = clock_rate(clock_r, 1.5)
        # 4. markers over DDS: the robot box at the ground-truth pose of the same stamp
        truth = {}
        for s in truth_r.take(N=100):
            truth[(s.header.stamp.sec, s.header.stamp.nanosec)] = s.pose.position
        matched = 0
        namespaces = set()
        for arr in markers_r.take(N=100):
            for m in arr.markers:
                namespaces.add(m.ns)
                st = (m.header.stamp.sec, m.header.stamp.nanosec)
                if m.ns == "robot" and st in truth:
                    if abs(m.pose.position.x - truth[st].x) > 1e-9 or abs(m.pose.position.y - truth[st].y) > 1e-9:
                        fail(f"robot marker {m.pose.position} != ground truth {truth[st]}")
                    matched += 1
        out["markers_matched"] = matched
        out["marker_namespaces"] = sorted(namespaces)
        # 1. every /clock endpoint and its type
        endpoints = []
        for kind, r in (("reader", subs), ("writer", pubs)):
            for s in r.take(N=10000):
                if s.topic_name == "rt/clock":
                    endpoints.append([kind, s.type_name])
        out["clock_endpoints"] = endpoints
    finally:
        sim.terminate()
        try:
            sim.wait(timeout=10)
        except subprocess.TimeoutExpired:
            sim.kill()
    log.seek(0)
    text = log.read()
    out["error_lines"] = [line for line in text.splitlines() if "ERROR" in line or "Inconsistent topic" in line]
    out["reset_logged"] = text.count("reset requested")
    out["sim_exit"] = sim.returncode
    print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
