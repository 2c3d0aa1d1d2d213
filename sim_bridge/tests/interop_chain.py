"""Interop test: eslas_sim as "another robot" for eslas_input_abstractor, over Cyclone DDS.

usage: python interop_chain.py SIM_BINARY INPUT_ABSTRACTOR_BINARY PARAMS_FILE

Runs eslas_sim free-running and eslas_input_abstractor on the sim's odom and
ground_truth/goal, ground_truth/puck0 (frame check off: the sim's map and odom coincide),
publishing on perception_bridge. A cyclonedds reader compares the bridge's tuples with the
robot pose and the ground truth it reads itself. Prints "INTEROP OK". Run inside
/work/shared/bin/isolated.
"""

import math
import os
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "nodes", "runtime", "tests", "python"))
from ros_idl import (  # noqa: E402  (shared message types)
    Time, Clock, PerceptionTuple, Perception, Header, Point, Quaternion, Vector3, Pose,
    PoseWithCovariance, Twist, TwistWithCovariance, Odometry, MotorEffort, PoseStamped, fail
)
from node_procs import check_running, running  # noqa: E402


def main():
    sim_bin, ia_bin, params = sys.argv[1], sys.argv[2], sys.argv[3]
    with running(
        [sim_bin, "--ros-args", "--params-file", params],
        [
            ia_bin, "--ros-args", "--params-file", params,
            "-p", "frame_id:=off",
            "-p", "object_topics:=[ground_truth/goal, ground_truth/puck0]",
            "-r", "perception:=perception_bridge",
        ],
    ) as procs:
        run(procs)


def yaw(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def run(procs):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    reliable = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.History.KeepLast(10))
    bridge_r = DataReader(dp, Topic(dp, "rt/perception_bridge", Perception), qos=reliable)
    robot_r = DataReader(dp, Topic(dp, "rt/ground_truth/robot", PoseStamped), qos=reliable)
    goal_r = DataReader(dp, Topic(dp, "rt/ground_truth/goal", PoseStamped), qos=reliable)
    puck_r = DataReader(dp, Topic(dp, "rt/ground_truth/puck0", PoseStamped), qos=reliable)
    robot = goal = puck = None
    deadline = time.time() + 20
    while time.time() < deadline:
        check_running(procs)
        for r, name in ((robot_r, "robot"), (goal_r, "goal"), (puck_r, "puck")):
            s = r.take(N=100)
            if s:
                if name == "robot":
                    robot = s[-1]
                elif name == "goal":
                    goal = s[-1]
                else:
                    puck = s[-1]
        for b in bridge_r.take(N=100):
            v = {(t.object_id, t.property_id): t.value for t in b.tuples}
            if robot is None or goal is None or puck is None or ("puck0", "goal_distance") not in v:
                continue
            # The robot stands still (no command), so its pose is the same in every message.
            rx, ry, ryaw = robot.pose.position.x, robot.pose.position.y, yaw(robot.pose.orientation)
            gx, gy = goal.pose.position.x, goal.pose.position.y
            px, py = puck.pose.position.x, puck.pose.position.y
            want = {
                ("goal", "distance"): math.hypot(gx - rx, gy - ry),
                ("puck0", "distance"): math.hypot(px - rx, py - ry),
                ("puck0", "goal_distance"): math.hypot(gx - px, gy - py),
            }
            for k, x in want.items():
                if abs(v[k] - x) > 1e-6:
                    fail(f"bridge {k} = {v[k]} expected {x}")
            a = math.atan2(gy - ry, gx - rx) - ryaw
            a = math.atan2(math.sin(a), math.cos(a))
            if abs(v[("goal", "angle")] - a) > 1e-6:
                fail(f"bridge goal angle {v[('goal', 'angle')]} expected {a}")
            ba = math.atan2(ry - py, rx - px) - math.atan2(py - gy, px - gx)
            ba = math.atan2(math.sin(ba), math.cos(ba))
            if abs(v[("puck0", "behind_angle")] - ba) > 1e-6:
                fail(f"bridge puck0 behind_angle {v[('puck0', 'behind_angle')]} expected {ba}")
            print(f"chain ok: tick {b.tick}, goal {want[('goal', 'distance')]:.3f} m, puck {want[('puck0', 'distance')]:.3f} m", flush=True)
            print("INTEROP OK", flush=True)
            return
        time.sleep(0.05)
    fail("no matching perception from the bridge within 20 s")


if __name__ == "__main__":
    main()
