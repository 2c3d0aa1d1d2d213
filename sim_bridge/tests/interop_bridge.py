"""Interop test of the bridge nodes with Eclipse Cyclone DDS.

usage: python interop_bridge.py INPUT_ABSTRACTOR_BINARY EFFORT_TO_TWIST_BINARY

As "another robot" (a cyclonedds participant) it publishes nav_msgs/Odometry on odom and
geometry_msgs/PoseStamped on goal_pose and puck0_pose, and checks the Perception tuples of
eslas_input_abstractor; it publishes MotorEffort on motor_effort and checks the Twist
eslas_effort_to_twist sends on cmd_vel (scaled by the configured maxima, zero for a NaN
effort). Prints "INTEROP OK" at the end. Run inside /work/shared/bin/isolated.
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
    PoseWithCovariance, Twist, TwistWithCovariance, Odometry, MotorEffort, PoseStamped, fail
)
from node_procs import check_running, running  # noqa: E402


def quat(yaw):
    return Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def main():
    ia_bin, e2t_bin = sys.argv[1], sys.argv[2]
    with running(
        [ia_bin, "--ros-args", "-p", "period_s:=0.05"],
        [e2t_bin, "--ros-args", "-p", "max_speed_mps:=0.26", "-p", "max_turn_rate_radps:=1.82", "-p", "stop_after_s:=off"],
    ) as procs:
        run(procs)


def wait_for(reader, pred, what, procs, seconds=20):
    deadline = time.time() + seconds
    while time.time() < deadline:
        check_running(procs)
        for s in reader.take(N=100):
            if pred(s):
                return s
        time.sleep(0.02)
    fail(f"no {what} within {seconds} s")


def run(procs):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    reliable = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.History.KeepLast(10))
    lockstep = Qos(
        Policy.Reliability.Reliable(duration(milliseconds=100)),
        Policy.Durability.TransientLocal,
        Policy.History.KeepLast(16),
    )
    odom_w = DataWriter(dp, Topic(dp, "rt/odom", Odometry), qos=reliable)
    goal_w = DataWriter(dp, Topic(dp, "rt/goal_pose", PoseStamped), qos=reliable)
    puck_w = DataWriter(dp, Topic(dp, "rt/puck0_pose", PoseStamped), qos=reliable)
    perc_r = DataReader(dp, Topic(dp, "rt/perception", Perception), qos=lockstep)
    effort_w = DataWriter(dp, Topic(dp, "rt/motor_effort", MotorEffort), qos=reliable)
    twist_r = DataReader(dp, Topic(dp, "rt/cmd_vel", Twist), qos=reliable)

    zero36 = [0.0] * 36
    stamp = Time(100, 0)
    odom = Odometry(
        Header(stamp, "odom"),
        "base_link",
        PoseWithCovariance(Pose(Point(0.0, 0.0, 0.0), quat(math.pi / 2)), zero36),
        TwistWithCovariance(Twist(Vector3(0.3, 0.0, 0.0), Vector3(0.0, 0.0, -0.1)), zero36),
    )
    goal = PoseStamped(Header(stamp, "odom"), Pose(Point(1.0, 1.0, 0.0), quat(0.0)))
    puck = PoseStamped(Header(stamp, "odom"), Pose(Point(-1.0, 0.0, 0.0), quat(0.0)))

    def complete(p):
        keys = {(t.object_id, t.property_id) for t in p.tuples}
        return ("puck0", "goal_distance") in keys

    deadline = time.time() + 20
    got = None
    while time.time() < deadline and got is None:
        check_running(procs)
        odom_w.write(odom)
        goal_w.write(goal)
        puck_w.write(puck)
        for s in perc_r.take(N=100):
            if complete(s):
                got = s
        time.sleep(0.05)
    if got is None:
        fail("no complete perception from eslas_input_abstractor within 20 s")
    v = {(t.object_id, t.property_id): t.value for t in got.tuples}
    expect = {
        ("goal", "angle"): -math.pi / 4,
        ("goal", "distance"): math.sqrt(2),
        ("puck0", "angle"): math.pi / 2,
        ("puck0", "distance"): 1.0,
        ("puck0", "goal_distance"): math.sqrt(5),
        # robot (0, 0), puck (-1, 0), goal (1, 1): direction to the robot 0, away from the goal atan2(-1, -2)
        ("puck0", "behind_angle"): -math.atan2(-1.0, -2.0),
        ("robot", "speed"): 0.3,
        ("robot", "turn_rate"): -0.1,
    }
    for k, x in expect.items():
        if abs(v.get(k, float("nan")) - x) > 1e-9:
            fail(f"perception {k} = {v.get(k)} expected {x}")
    print(f"input abstractor ok: tick {got.tick}, {len(got.tuples)} tuples", flush=True)

    def twist_is(lin, ang):
        return lambda t: abs(t.linear.x - lin) < 1e-9 and abs(t.angular.z - ang) < 1e-9

    deadline = time.time() + 20
    ok = False
    while time.time() < deadline and not ok:
        effort_w.write(MotorEffort(stamp, 1, [50.0, -100.0]))
        for t in twist_r.take(N=100):
            if twist_is(0.13, -1.82)(t):
                ok = True
        time.sleep(0.05)
    if not ok:
        fail("no Twist (0.13, -1.82) for effort [50, -100]")
    print("effort to twist ok: [50, -100] -> (0.13 m/s, -1.82 rad/s)", flush=True)
    effort_w.write(MotorEffort(stamp, 2, [float("nan"), 0.0]))
    wait_for(twist_r, twist_is(0.0, 0.0), "zero Twist for a NaN effort", procs, 5)
    print("bad effort ok: robot stops", flush=True)
    print("INTEROP OK", flush=True)


if __name__ == "__main__":
    main()
