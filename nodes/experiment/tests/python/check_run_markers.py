"""Independent check of the markers in the ctf.mcap of a lockstep run over DDS (issue #32,
item 5: what eslas_sim publishes and eslas_monitor records, the running skill's name above
the robot).

usage: python check_run_markers.py CTF.mcap

Every `/markers` array is decoded twice, by the `mcap` reader with `mcap-ros2-support` (from
the schema in the file) and by `rosbags` (its own ROS 2 Jazzy definition, from the raw CDR),
which must agree. Then, at each array's stamp:
- the robot marker's pose equals the recorded `/ground_truth/robot` of the same stamp
  (rosbags, geometry_msgs/msg/PoseStamped), and so does the skill text's x, y;
- the skill text (TEXT_VIEW_FACING) names a skill AMAF reported running
  (`/skill_status`, decoded from the file's schema) at most 2 s of sim time before.
Prints one JSON report (arrays, compared with ground truth, texts by name); exits 1 on
the first mismatch.
"""
import json
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.typesys import Stores, get_typestore

from marker_decoders import MARKER_ARRAY, agree, yaw


def fail(msg):
    print(f"check_run_markers: {msg}", file=sys.stderr)
    sys.exit(1)


def ns_of(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def main():
    path = sys.argv[1]
    ts = get_typestore(Stores.ROS2_JAZZY)
    truth = {}
    statuses = []  # (stamp ns, skill_id)
    arrays = []  # (mcap-ros2 decoded, rosbags decoded)
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(
                topics=["/markers", "/ground_truth/robot", "/skill_status"]):
            if channel.topic == "/ground_truth/robot":
                raw = ts.deserialize_cdr(message.data, "geometry_msgs/msg/PoseStamped")
                truth[ns_of(raw.header.stamp)] = raw.pose
            elif channel.topic == "/skill_status":
                if decoded.skill_id:
                    statuses.append((ns_of(decoded.stamp), decoded.skill_id))
            else:
                if schema.name != MARKER_ARRAY:
                    fail(f"schema {schema.name}")
                arrays.append((decoded, ts.deserialize_cdr(message.data, MARKER_ARRAY)))
    if not arrays:
        fail("no /markers in the recording")
    compared = 0
    texts = {}
    for decoded, raw in arrays:
        m = agree(decoded, raw, fail)
        stamp = ns_of(decoded.markers[0].header.stamp)
        robot = m[("robot", 0)]
        text = m[("skill", 0)]
        pose = truth.get(stamp)
        if pose is not None:
            for what, got, want in (("x", robot.pose.position.x, pose.position.x),
                                    ("y", robot.pose.position.y, pose.position.y),
                                    ("yaw", yaw(robot.pose.orientation), yaw(pose.orientation))):
                if abs(got - want) > 1e-9:
                    fail(f"robot marker {what} {got} != ground truth {want} at {stamp} ns")
            compared += 1
        if text.action == 0:
            if text.type != 9:
                fail(f"skill marker of type {text.type}")
            if abs(text.pose.position.x - robot.pose.position.x) > 1e-9 or \
                    abs(text.pose.position.y - robot.pose.position.y) > 1e-9 or \
                    text.pose.position.z <= robot.pose.position.z:
                fail("the skill's name is not above the robot")
            recent = {s for t, s in statuses if stamp - 2_000_000_000 <= t <= stamp}
            if text.text not in recent:
                fail(f"skill text {text.text!r} at {stamp} ns: AMAF ran {sorted(recent)} in the 2 s before")
            texts[text.text] = texts.get(text.text, 0) + 1
    print(json.dumps({"arrays": len(arrays), "compared": compared, "texts": texts}), flush=True)


if __name__ == "__main__":
    main()
