#!/usr/bin/env python3
"""An independent ROS 2 peer on Cyclone DDS (Python `cyclonedds`, pinned 11.0.1) for the
eslas_runtime interop tests. It speaks raw DDS with the ROS 2 topic and type names, exactly
as an rmw_cyclonedds node would, so it checks the runtime's names, types, QoS and CDR.

Scenario `demo` (against `eslas_demo_node --ros-args -r __ns:=/<ns> -r perception:=<remapped>`):
  1. read one Perception on rt/<ns>/<remapped>;
  2. publish rosgraph_msgs/Clock on rt/clock and geometry_msgs/Twist on rt/<ns>/cmd_vel,
     and read the node's echo on rt/<ns>/eslas_demo_node/echo until its node time equals the
     published sim time, and a Perception stamped with that sim time;
     and the node's /rosout log of that Twist (logger <ns>.<node>, stamped with sim time);
  3. read ros_discovery_info until a participant lists the node under <ns>.
Prints one JSON object on stdout; exits 1 (with the reason on stderr) on a timeout.
"""
import argparse
import json
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from ros_idl import (  # noqa: E402  (shared message types)
    Time, Clock, Perception, Vector3, Twist, ParticipantEntitiesInfo, Log
)


RELIABLE = Policy.Reliability.Reliable(duration(seconds=1))
DEFAULT_QOS = Qos(RELIABLE, Policy.Durability.Volatile, Policy.History.KeepLast(10))
CLOCK_QOS = Qos(Policy.Reliability.BestEffort, Policy.Durability.Volatile, Policy.History.KeepLast(1))
DISCOVERY_QOS = Qos(RELIABLE, Policy.Durability.TransientLocal, Policy.History.KeepLast(1))


def fail(msg):
    print(f"cyclone_peer: {msg}", file=sys.stderr)
    sys.exit(1)


def perception_json(p):
    return {
        "stamp": {"sec": p.stamp.sec, "nanosec": p.stamp.nanosec},
        "tick": p.tick,
        "tuples": [{"object_id": t.object_id, "property_id": t.property_id, "value": t.value} for t in p.tuples],
    }


def take(reader, typ):
    return [s for s in reader.take(N=64) if isinstance(s, typ)]


def demo(args):
    dp = DomainParticipant(args.domain)
    ns = args.ns.rstrip("/")
    deadline = time.monotonic() + args.timeout
    result = {}

    # 1. Perception on the remapped topic
    perception_topic = Topic(dp, f"rt{ns}/{args.perception}", Perception, qos=DEFAULT_QOS)
    perception_reader = DataReader(dp, perception_topic, qos=DEFAULT_QOS)
    echo_topic = Topic(dp, f"rt{ns}/eslas_demo_node/echo", Perception, qos=DEFAULT_QOS)
    echo_reader = DataReader(dp, echo_topic, qos=DEFAULT_QOS)
    discovery_topic = Topic(dp, "ros_discovery_info", ParticipantEntitiesInfo, qos=DISCOVERY_QOS)
    discovery_reader = DataReader(dp, discovery_topic, qos=DISCOVERY_QOS)
    rosout_reader = DataReader(dp, Topic(dp, "rt/rosout", Log, qos=DEFAULT_QOS), qos=DEFAULT_QOS)
    clock_writer = DataWriter(dp, Topic(dp, "rt/clock", Clock, qos=CLOCK_QOS), qos=CLOCK_QOS)
    twist_writer = DataWriter(dp, Topic(dp, f"rt{ns}/cmd_vel", Twist, qos=DEFAULT_QOS), qos=DEFAULT_QOS)

    while "perception" not in result:
        got = take(perception_reader, Perception)
        if got:
            result["perception"] = perception_json(got[0])
        elif time.monotonic() > deadline:
            fail(f"no Perception on rt{ns}/{args.perception} within {args.timeout} s")
        else:
            time.sleep(0.02)

    # 2. sim time and cmd_vel
    sim = Time(sec=args.clock_sec, nanosec=args.clock_nanosec)
    sim_s = sim.sec + sim.nanosec * 1e-9
    twist = Twist(linear=Vector3(args.linear_x, 0.0, 0.0), angular=Vector3(0.0, 0.0, args.angular_z))
    logger = ns.strip("/").replace("/", ".") + "." + args.node if ns else args.node
    while not all(k in result for k in ("echo", "stamped_perception", "rosout")):
        clock_writer.write(Clock(clock=sim))
        twist_writer.write(twist)
        for e in take(echo_reader, Perception):
            values = {(t.object_id, t.property_id): t.value for t in e.tuples}
            if abs(values.get(("clock", "now_s"), -1.0) - sim_s) < 1e-6:
                result["echo"] = perception_json(e)
        for p in take(perception_reader, Perception):
            if (p.stamp.sec, p.stamp.nanosec) == (sim.sec, sim.nanosec):
                result["stamped_perception"] = perception_json(p)
        for log in take(rosout_reader, Log):
            if log.name == logger and "cmd_vel" in log.msg:
                result["rosout"] = {"name": log.name, "level": log.level, "msg": log.msg,
                                    "stamp": {"sec": log.stamp.sec, "nanosec": log.stamp.nanosec}}
        if time.monotonic() > deadline:
            fail(f"sim time / cmd_vel echo / rosout not seen within {args.timeout} s (have {sorted(result)})")
        time.sleep(0.05)

    # 3. ros_discovery_info
    while "node" not in result:
        for info in take(discovery_reader, ParticipantEntitiesInfo):
            for n in info.node_entities_info_seq:
                if n.node_namespace == ns and n.node_name == args.node:
                    result["node"] = {
                        "namespace": n.node_namespace,
                        "name": n.node_name,
                        "readers": len(n.reader_gid_seq),
                        "writers": len(n.writer_gid_seq),
                    }
        if "node" not in result:
            if time.monotonic() > deadline:
                fail(f"node {ns}/{args.node} not in ros_discovery_info within {args.timeout} s")
            time.sleep(0.05)

    print(json.dumps(result), flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario", choices=["demo"])
    ap.add_argument("--domain", type=int, default=0)
    ap.add_argument("--ns", default="/robot1")
    ap.add_argument("--node", default="eslas_demo_node")
    ap.add_argument("--perception", default="percept_remapped")
    ap.add_argument("--clock-sec", type=int, default=1000)
    ap.add_argument("--clock-nanosec", type=int, default=250000000)
    ap.add_argument("--linear-x", type=float, default=0.7)
    ap.add_argument("--angular-z", type=float, default=-0.3)
    ap.add_argument("--timeout", type=float, default=30.0)
    args = ap.parse_args()
    demo(args)


if __name__ == "__main__":
    main()
