"""Lockstep interop test of the eslas_sim node with Eclipse Cyclone DDS.

usage: python interop_lockstep.py SIM_BINARY PARAMS_FILE TICKS

Starts the simulator in lockstep mode and plays the AMAF side of the tick protocol: for
every Perception k (k < TICKS) it publishes one MotorEffort of tick k with a scripted
effort ([(37 k) % 201 - 100, (91 k) % 201 - 100]). At Perception TICKS it prints
"FINAL <tick> <odom x> <odom y> <goal distance>" (odom of the same stamp), which the Rust
test compares bit for bit with the in-process World. Run inside /work/shared/bin/isolated.
"""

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
    PoseWithCovariance, Twist, TwistWithCovariance, Odometry, MotorEffort, fail
)
from node_procs import running  # noqa: E402


def scripted(k):
    return [float((k * 37) % 201 - 100), float((k * 91) % 201 - 100)]


def main():
    sim_bin, params, ticks = sys.argv[1], sys.argv[2], int(sys.argv[3])
    with running([sim_bin, "--ros-args", "--params-file", params, "-p", "lockstep:=true"]) as (sim,):
        run(sim, ticks)


def run(sim, ticks):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    lockstep = Qos(
        Policy.Reliability.Reliable(duration(milliseconds=100)),
        Policy.Durability.TransientLocal,
        Policy.History.KeepLast(16),
    )
    reliable = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.History.KeepLast(100))
    perc_r = DataReader(dp, Topic(dp, "rt/perception", Perception), qos=lockstep)
    odom_r = DataReader(dp, Topic(dp, "rt/odom", Odometry), qos=reliable)
    effort_w = DataWriter(dp, Topic(dp, "rt/motor_effort", MotorEffort), qos=lockstep)
    answered = set()
    odom_by_stamp = {}
    final = None
    deadline = time.time() + 60
    while time.time() < deadline:
        if sim.poll() is not None:
            fail(f"eslas_sim exited with {sim.returncode}")
        for o in odom_r.take(N=100):
            odom_by_stamp[(o.header.stamp.sec, o.header.stamp.nanosec)] = o
        for p in perc_r.take(N=100):
            if p.tick < ticks and p.tick not in answered:
                answered.add(p.tick)
                effort_w.write(MotorEffort(p.stamp, p.tick, scripted(p.tick)))
            elif p.tick == ticks:
                final = p
            elif p.tick > ticks:
                fail(f"perception of tick {p.tick} beyond {ticks}: the sim stepped without an effort")
        if final is not None:
            key = (final.stamp.sec, final.stamp.nanosec)
            if key in odom_by_stamp:
                o = odom_by_stamp[key]
                gd = [t.value for t in final.tuples if t.object_id == "goal" and t.property_id == "distance"]
                if len(answered) != ticks:
                    fail(f"answered {len(answered)} ticks, expected {ticks}")
                # No perception beyond the last tick may arrive (we sent no effort for it).
                time.sleep(0.5)
                for p in perc_r.take(N=100):
                    if p.tick > ticks:
                        fail(f"perception of tick {p.tick} without an effort")
                print(f"FINAL {final.tick} {o.pose.pose.position.x!r} {o.pose.pose.position.y!r} {gd[0]!r}", flush=True)
                return
        time.sleep(0.002)
    fail(f"timed out: answered {len(answered)} ticks, final {final is not None}")


if __name__ == "__main__":
    main()
