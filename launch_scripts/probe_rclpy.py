#!/usr/bin/env python3
"""A by-hand probe of ROS 2 habits with a real ROS 2 client library: rclpy over
rmw_fastrtps_cpp (the PyPI wheels `ros-rclpy`, `ros-rmw-fastrtps-cpp`, `ros-std-srvs`; not
part of CI, which uses the lighter Python cyclonedds / rosbags / mcap peers).

usage (inside a private network namespace, with `eslas_sim` running free in the same
ROS_DOMAIN_ID, e.g. via launch_scripts/probe_rclpy.sh):
    python probe_rclpy.py [--node /eslas_sim]

What `ros2 node list`, `ros2 topic list -t`, `ros2 param list/get/describe/set`,
`ros2 service call /reset std_srvs/srv/Empty` and `ros2 topic echo /parameter_events` would
show, through rclpy's own graph API and parameter client. Prints one JSON object.
"""
import argparse
import json
import time

import rclpy
from rcl_interfaces.msg import ParameterEvent
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Empty


def wait(node, future, seconds=10.0):
    rclpy.spin_until_future_complete(node, future, timeout_sec=seconds)
    if not future.done():
        raise SystemExit(f"probe_rclpy: no answer within {seconds} s")
    return future.result()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", default="/eslas_sim")
    a = ap.parse_args()
    rclpy.init()
    node = rclpy.create_node("rclpy_probe")
    from rclpy.utilities import get_rmw_implementation_identifier
    out = {"rmw": get_rmw_implementation_identifier()}
    events = []
    node.create_subscription(
        ParameterEvent, "/parameter_events", lambda m: events.append(m),
        QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL))
    clocks = []
    node.create_subscription(Clock, "/clock", lambda m: clocks.append((time.time(), m.clock.sec + m.clock.nanosec * 1e-9)),
                             QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    client = AsyncParameterClient(node, a.node)
    if not client.wait_for_services(timeout_sec=15.0):
        raise SystemExit("probe_rclpy: parameter services not found")
    names = wait(node, client.list_parameters()).result.names
    out["list_count"] = len(names)
    out["list_has"] = {n: n in names for n in ("real_time_factor", "aux_period_ticks", "dt_s", "log_level", "use_sim_time")}
    got = wait(node, client.get_parameters(["real_time_factor", "aux_period_ticks", "dt_s"])).values
    out["get"] = {n: parameter_value_to_python(v)
                  for n, v in zip(["real_time_factor", "aux_period_ticks", "dt_s"], got)}
    desc = wait(node, client.describe_parameters(["aux_period_ticks", "real_time_factor"])).descriptors
    out["describe"] = {d.name: {"read_only": d.read_only, "description": d.description,
                                "floating_point_range": [(r.from_value, r.to_value) for r in d.floating_point_range]}
                       for d in desc}
    res = wait(node, client.set_parameters([Parameter("real_time_factor", value=4.0),
                                            Parameter("dt_s", value=0.2),
                                            Parameter("real_time_factor", value=-1.0)])).results
    out["set"] = [{"successful": r.successful, "reason": r.reason} for r in res]
    # the sim's speed after real_time_factor:=4 (the refused -1 left it at 4)
    clocks.clear()
    end = time.time() + 1.5
    while time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    if len(clocks) > 2:
        out["rtf_after_set"] = (clocks[-1][1] - clocks[0][1]) / (clocks[-1][0] - clocks[0][0])
    wait(node, client.set_parameters([Parameter("real_time_factor", value=1.0)]))
    reset = node.create_client(Empty, "/reset")
    if not reset.wait_for_service(timeout_sec=10.0):
        raise SystemExit("probe_rclpy: /reset not found")
    wait(node, reset.call_async(Empty.Request()))
    out["reset"] = True
    out["nodes"] = sorted(f"{ns.rstrip('/')}/{n}" for n, ns in node.get_node_names_and_namespaces())
    out["topic_types"] = {t: ty for t, ty in node.get_topic_names_and_types()
                          if t in ("/clock", "/markers", "/perception", "/parameter_events", "/tf_static")}
    mine = [e for e in events if e.node == a.node]
    out["parameter_events"] = {"new_at_start": sum(len(e.new_parameters) for e in mine),
                               "changed": sorted({p.name for e in mine for p in e.changed_parameters})}
    print(json.dumps(out), flush=True)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
