"""The two independent decodings of a `visualization_msgs/msg/MarkerArray` in an MCAP file,
shared by check_markers.py and check_run_markers.py.

`mcap` with `mcap-ros2-support` decodes from the ros2msg schema the file carries; `rosbags`
decodes the raw CDR with its own ROS 2 Jazzy definition. `agree` checks that both give the
same markers (ids, types, actions, texts, positions and scales, to the bit).
"""
import math

MARKER_ARRAY = "visualization_msgs/msg/MarkerArray"


def yaw(q):
    """Yaw of a quaternion, rad."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def agree(decoded, raw, fail):
    """The markers of one array by (ns, id), after checking that the mcap-ros2 decoding
    `decoded` and the rosbags decoding `raw` agree; `fail(msg)` on the first difference."""
    if len(raw.markers) != len(decoded.markers):
        fail("the two decoders disagree on the number of markers")
    m = {}
    for a, b in zip(decoded.markers, raw.markers):
        for field in ("ns", "id", "type", "action", "text"):
            if getattr(a, field) != getattr(b, field):
                fail(f"decoders disagree on {field}")
        for axis in ("x", "y", "z"):
            if getattr(a.pose.position, axis) != getattr(b.pose.position, axis):
                fail("decoders disagree on a position")
            if getattr(a.scale, axis) != getattr(b.scale, axis):
                fail("decoders disagree on a scale")
        m[(a.ns, a.id)] = a
    return m
