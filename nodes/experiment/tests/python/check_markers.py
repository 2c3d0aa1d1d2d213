"""Independent check of the markers in an ESLAS MCAP recording (issue #32, item 5).

usage: python check_markers.py FILE.mcap GROUND_TRUTH.json

Reads every message on `/markers` twice, with two independent decoders: the `mcap` reader
with `mcap-ros2-support` (which parses the ros2msg schema the file carries) and `rosbags`
(its own ROS 2 Jazzy definition of visualization_msgs/msg/MarkerArray, from the raw CDR).
Both must agree; the poses and sizes are compared with the ground truth the test wrote
(robot, pucks, goal, arena and walls, the skill's name) at each marker array's stamp.
Prints one JSON report; exits 1 on the first mismatch.
"""
import json
import math
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.typesys import Stores, get_typestore

from marker_decoders import MARKER_ARRAY, agree, yaw


def fail(msg):
    print(f"check_markers: {msg}", file=sys.stderr)
    sys.exit(1)


def close(a, b, what, tol=1e-9):
    if abs(a - b) > tol:
        fail(f"{what}: {a} != {b}")


def angle_close(a, b, what, tol=1e-9):
    d = math.atan2(math.sin(a - b), math.cos(a - b))
    if abs(d) > tol:
        fail(f"{what}: yaw {a} != {b}")


def main():
    path, truth_path = sys.argv[1], sys.argv[2]
    truth = json.load(open(truth_path))
    by_stamp = {(s["sec"], s["nanosec"]): s for s in truth["snapshots"]}
    ts = get_typestore(Stores.ROS2_JAZZY)
    checked = 0
    texts = []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(topics=["/markers"]):
            if schema.name != MARKER_ARRAY:
                fail(f"schema {schema.name}")
            raw = ts.deserialize_cdr(message.data, MARKER_ARRAY)
            m = agree(decoded, raw, fail)
            for a in decoded.markers:
                if a.header.frame_id != "map":
                    fail(f"frame {a.header.frame_id}")
            st = decoded.markers[0].header.stamp
            snap = by_stamp.get((st.sec, st.nanosec))
            if snap is None:
                fail(f"no ground truth at stamp {st.sec}.{st.nanosec}")
            r = m[("robot", 0)]
            close(r.pose.position.x, snap["robot"][0], "robot x")
            close(r.pose.position.y, snap["robot"][1], "robot y")
            angle_close(yaw(r.pose.orientation), snap["robot"][2], "robot")
            close(r.scale.x, truth["robot_length_m"], "robot length")
            close(r.scale.y, truth["robot_width_m"], "robot width")
            for i, p in enumerate(snap["pucks"]):
                pk = m[("pucks", i)]
                close(pk.pose.position.x, p[0], f"puck{i} x")
                close(pk.pose.position.y, p[1], f"puck{i} y")
                close(pk.scale.x, 2 * truth["puck_radius_m"], f"puck{i} diameter")
            g = m[("goal", 0)]
            close(g.pose.position.x, truth["goal"][0], "goal x")
            close(g.pose.position.y, truth["goal"][1], "goal y")
            close(g.scale.x, 2 * truth["goal"][2], "goal diameter")
            hh = truth["arena_height_m"] / 2 + truth["wall_thickness_m"] / 2
            hw = truth["arena_width_m"] / 2 + truth["wall_thickness_m"] / 2
            close(m[("walls", 0)].pose.position.y, hh, "wall +y")
            close(m[("walls", 1)].pose.position.y, -hh, "wall -y")
            close(m[("walls", 2)].pose.position.x, hw, "wall +x")
            close(m[("walls", 3)].pose.position.x, -hw, "wall -x")
            s = m[("skill", 0)]
            if snap["skill"] is None:
                if s.action != 2:
                    fail("skill text not deleted without a skill")
            else:
                if s.text != snap["skill"] or s.type != 9:
                    fail(f"skill text {s.text!r} != {snap['skill']!r}")
                close(s.pose.position.x, snap["robot"][0], "skill text above the robot")
                texts.append(s.text)
            checked += 1
    if checked != len(truth["snapshots"]):
        fail(f"{checked} marker arrays for {len(truth['snapshots'])} snapshots")
    print(json.dumps({"checked": checked, "texts": sorted(set(texts))}), flush=True)


if __name__ == "__main__":
    main()
