"""Interop test of the eslas_sim node with an independent DDS stack (Eclipse Cyclone DDS).

usage: python interop_sim.py SIM_BINARY PARAMS_FILE

Starts the simulator free-running at real time, then, as a cyclonedds participant:
reads /clock, perception and odom; publishes geometry_msgs/Twist on cmd_vel and checks
that the robot moves; stops publishing and checks that the watchdog stops the robot.
Must run inside a private network namespace (/work/shared/bin/isolated). Prints one
line per check and "INTEROP OK" at the end; exits non-zero on the first failure.
"""

import math
import os
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "nodes", "runtime", "tests", "python"))
from ros_idl import (  # noqa: E402  (shared message types)
    Time, Clock, PerceptionTuple, Perception, Header, Point, Quaternion, Vector3, Pose,
    PoseWithCovariance, Twist, TwistWithCovariance, Odometry, fail
)
from node_procs import running  # noqa: E402


def main():
    sim_bin, params = sys.argv[1], sys.argv[2]
    # Exactly as a user starts it: the parameter file alone must give free-running at real time.
    with running([sim_bin, "--ros-args", "--params-file", params]) as (sim,):
        run(sim)


def latest(reader):
    samples = reader.take(N=100)
    return samples[-1] if samples else None


def run(sim):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    best_effort = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(5))
    reliable = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.History.KeepLast(10))
    clock_r = DataReader(dp, Topic(dp, "rt/clock", Clock), qos=best_effort)
    perc_r = DataReader(dp, Topic(dp, "rt/perception", Perception), qos=reliable)
    odom_r = DataReader(dp, Topic(dp, "rt/odom", Odometry), qos=reliable)
    cmd_w = DataWriter(dp, Topic(dp, "rt/cmd_vel", Twist), qos=reliable)

    got = {}
    deadline = time.time() + 20
    while time.time() < deadline and len(got) < 3:
        if sim.poll() is not None:
            fail(f"eslas_sim exited with {sim.returncode}")
        for name, r in (("clock", clock_r), ("perception", perc_r), ("odom", odom_r)):
            s = latest(r)
            if s is not None:
                got[name] = s
        time.sleep(0.05)
    for name in ("clock", "perception", "odom"):
        if name not in got:
            fail(f"no {name} sample within 20 s")
    c = got["clock"].clock
    if c.sec == 0 and c.nanosec == 0:
        fail("/clock is 0")
    print(f"clock ok: {c.sec}.{c.nanosec:09d}", flush=True)
    p = got["perception"]
    keys = {(t.object_id, t.property_id) for t in p.tuples}
    for k in [("goal", "angle"), ("goal", "distance"), ("puck0", "angle"), ("puck0", "distance"), ("puck0", "behind_angle")]:
        if k not in keys:
            fail(f"perception lacks {k}: {sorted(keys)}")
    print(f"perception ok: tick {p.tick}, {len(p.tuples)} tuples", flush=True)
    o = got["odom"]
    if o.header.frame_id != "odom" or o.child_frame_id != "base_link":
        fail(f"odom frames {o.header.frame_id} -> {o.child_frame_id}")
    x0, y0 = o.pose.pose.position.x, o.pose.pose.position.y
    print(f"odom ok: ({x0:.3f}, {y0:.3f})", flush=True)

    # Drive forward with cmd_vel for 3 s, and compare sim time with wall time meanwhile.
    cmd = Twist(Vector3(0.4, 0.0, 0.0), Vector3(0.0, 0.0, 0.0))
    latest(clock_r)
    c0, w0 = None, None
    end = time.time() + 3.0
    while time.time() < end:
        cmd_w.write(cmd)
        c = latest(clock_r)
        if c is not None:
            if c0 is None:
                c0, w0 = c.clock.sec + c.clock.nanosec * 1e-9, time.time()
            c1, w1 = c.clock.sec + c.clock.nanosec * 1e-9, time.time()
        time.sleep(0.1)
    if c0 is None or w1 - w0 < 2.0:
        fail("too few /clock samples while driving")
    rtf = (c1 - c0) / (w1 - w0)
    if not 0.8 < rtf < 1.2:
        fail(f"sim runs at {rtf:.2f}x real time, expected 1")
    print(f"real time ok: {rtf:.2f}x", flush=True)
    time.sleep(0.3)
    o = None
    for _ in range(40):
        o = latest(odom_r) or o
        if o is not None:
            break
        time.sleep(0.05)
    if o is None:
        fail("no odom after driving")
    moved = math.hypot(o.pose.pose.position.x - x0, o.pose.pose.position.y - y0)
    if moved < 0.5:
        fail(f"robot moved only {moved:.3f} m under cmd_vel 0.4 m/s for 3 s")
    print(f"cmd_vel ok: moved {moved:.2f} m, speed {o.twist.twist.linear.x:.2f} m/s", flush=True)

    # Stop publishing: the watchdog (0.5 s) and the braking (1 s) stop the robot.
    time.sleep(2.5)
    latest(odom_r)
    time.sleep(0.3)
    o = latest(odom_r)
    if o is None:
        fail("no odom after stopping")
    if abs(o.twist.twist.linear.x) > 0.02:
        fail(f"watchdog did not stop the robot: {o.twist.twist.linear.x:.3f} m/s")
    print("watchdog ok: robot stopped", flush=True)
    print("INTEROP OK", flush=True)


if __name__ == "__main__":
    main()
