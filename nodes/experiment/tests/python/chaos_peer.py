#!/usr/bin/env python3
"""A hostile ROS 2 peer on Cyclone DDS (Python `cyclonedds`, pinned 11.0.1): while a
lockstep node set runs (launch_scripts/ctf.sh), it publishes on every tick topic what must
neither stall nor steer the run (docs/interfaces.md, "Input that cannot stall or steer a
run"), from participants of its own:

  malformed   per topic: a std_msgs/String of twelve "x" under the topic's type (decodes
              with an impossible stamp), a 1-byte sample (too short) and a valid message
              followed by 8 more bytes (trailing bytes);
  future      per topic: valid messages of ticks k+1, k+2, k+1000, 2^63 and 2^64-1 (k: the
              latest perception seen), with the contents that stalled the set before
              (StrategyState command_tick == tick, SkillStatus catalog_version 4e9);
  current     per topic: valid messages of the ticks k-5 .. k+20 (some race the set's
              own message of their tick: another writer's, so they must be ignored);
  flood       per topic: 1,100 distinct future ticks k+3 .. k+1102;
  clock       a geometry_msgs/Twist under the rosgraph_msgs/Clock type on /clock;
  early       at once, before the set runs: valid messages of ticks 2 .. 201 per topic (kept
              in the writer's transient-local history, so every reader gets them when it
              matches: beyond the window of a node that has not answered tick 0 yet).

Waits for a perception of tick >= --after before it sends the rest (the set has pinned
its writers by then). Prints one JSON object on stdout: the messages sent per topic and case.
Exits 1 (with the reason on stderr) on a timeout.
"""
import argparse
import json
import sys
import time
import os
from dataclasses import dataclass

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "runtime", "tests", "python"))

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.types import float64, int32, sequence, uint8, uint32, uint64  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

from ros_idl import Time, Perception, PerceptionTuple, Vector3, MotorEffort  # noqa: E402

RELIABLE = Policy.Reliability.Reliable(duration(seconds=1))
# The set's readers are transient-local: only a transient-local writer matches them.
LOCKSTEP_QOS = Qos(RELIABLE, Policy.Durability.TransientLocal, Policy.History.KeepLast(16))
FLOOD_QOS = Qos(RELIABLE, Policy.Durability.TransientLocal, Policy.History.KeepLast(2000))
CLOCK_QOS = Qos(Policy.Reliability.BestEffort, Policy.Durability.Volatile, Policy.History.KeepLast(1))


@dataclass
class DriveState(IdlStruct, typename="eslas_msgs::msg::dds_::DriveState_"):
    name: str
    mu: float64
    threshold: float64
    dmu_dt: float64
    reward_lump: float64
    reward_rate: float64


@dataclass
class Motivation(IdlStruct, typename="eslas_msgs::msg::dds_::Motivation_"):
    stamp: Time
    tick: uint64
    drives: sequence[DriveState]
    selected: int32
    selected_name: str
    wellbeing: float64


@dataclass
class SkillCommand(IdlStruct, typename="eslas_msgs::msg::dds_::SkillCommand_"):
    stamp: Time
    tick: uint64
    command_id: uint64
    skill_id: str
    targets: sequence[str]
    deadline_s: float64


@dataclass
class SkillStatus(IdlStruct, typename="eslas_msgs::msg::dds_::SkillStatus_"):
    stamp: Time
    tick: uint64
    command_id: uint64
    skill_id: str
    targets: sequence[str]
    status: uint8
    progress: float64
    error: float64
    catalog_version: uint32


@dataclass
class StrategyState(IdlStruct, typename="eslas_msgs::msg::dds_::StrategyState_"):
    stamp: Time
    tick: uint64
    drive: str
    region: int32
    regions: uint32
    experience: uint32
    value: float64
    action: str
    targets: sequence[str]
    command_id: uint64
    command_tick: uint64


@dataclass
class EpisodeEvent(IdlStruct, typename="eslas_msgs::msg::dds_::EpisodeEvent_"):
    stamp: Time
    tick: uint64
    episode: uint32
    outcome: uint8
    duration_s: float64
    object_id: str


@dataclass
class Reference(IdlStruct, typename="eslas_msgs::msg::dds_::Reference_"):
    control: str
    property: str
    target_index: uint32
    weight: float64
    relative_to_index: int32
    relation: str
    beyond_m: float64


@dataclass
class WeightedAction(IdlStruct, typename="eslas_msgs::msg::dds_::WeightedAction_"):
    control: str
    property: str
    target_index: uint32
    shape: str
    scale: float64
    start: float64
    relative_to_index: int32
    relation: str
    beyond_m: float64


@dataclass
class ActionStep(IdlStruct, typename="eslas_msgs::msg::dds_::ActionStep_"):
    references: sequence[Reference]
    success_threshold: float64
    precondition_threshold: float64
    actions: sequence[WeightedAction]
    keep_out_index: int32
    keep_out_property: str
    keep_out_min: float64


@dataclass
class SkillDefinition(IdlStruct, typename="eslas_msgs::msg::dds_::SkillDefinition_"):
    id: str
    kind: uint8
    control: str
    property: str
    targets: uint32
    default_targets: sequence[str]
    steps: sequence[ActionStep]
    score: float64


@dataclass
class SkillCatalog(IdlStruct, typename="eslas_msgs::msg::dds_::SkillCatalog_"):
    stamp: Time
    version: uint32
    skills: sequence[SkillDefinition]


def stamp(tick):
    return Time(sec=int32(tick // 10 % 2**31), nanosec=uint32(tick % 10 * 100_000_000))


def forged(kind, tick):
    """A valid message of `kind` for `tick`, with the contents that stalled the set before."""
    s = stamp(tick)
    if kind == "perception":
        return Perception(stamp=s, tick=tick, tuples=[PerceptionTuple("puck0", "distance", 0.1)])
    if kind == "motivation":
        return Motivation(stamp=s, tick=tick, drives=[DriveState("excitation", 9.0, 0.0, 0.0, 100.0, 0.0)],
                          selected=0, selected_name="excitation", wellbeing=9.0)
    if kind == "strategy_state":
        return StrategyState(stamp=s, tick=tick, drive="excitation", region=0, regions=1, experience=1,
                             value=0.0, action="train", targets=[], command_id=10**9, command_tick=tick)
    if kind == "skill_command":
        return SkillCommand(stamp=s, tick=tick, command_id=10**9, skill_id="train", targets=[], deadline_s=0.0)
    if kind == "skill_status":
        return SkillStatus(stamp=s, tick=tick, command_id=0, skill_id="train", targets=[], status=1,
                           progress=0.0, error=0.0, catalog_version=4_000_000_000)
    if kind == "motor_effort":
        return MotorEffort(stamp=s, tick=tick, effort=[100.0, 100.0])
    if kind == "episode_event":
        return EpisodeEvent(stamp=s, tick=tick, episode=0, outcome=0, duration_s=1.0, object_id="puck0")
    raise ValueError(kind)


TYPES = {
    "perception": "Perception", "motivation": "Motivation", "strategy_state": "StrategyState",
    "skill_command": "SkillCommand", "skill_status": "SkillStatus", "motor_effort": "MotorEffort",
    "episode_event": "EpisodeEvent",
}


def wrong_types(kind):
    """Classes of wrong layouts under `kind`'s DDS type name."""
    typename = f"eslas_msgs::msg::dds_::{TYPES[kind]}_"

    @dataclass
    class AsString(IdlStruct, typename=typename):
        data: str

    @dataclass
    class Short(IdlStruct, typename=typename):
        data: uint8

    base = type(forged(kind, 0))
    fields = dict(base.__annotations__)
    fields["extra"] = uint64
    Trailing = dataclass(type("Trailing", (IdlStruct,), {"__annotations__": fields}, typename=typename))
    return AsString, Short, Trailing, base


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--after", type=int, default=30, help="start after a perception of this tick")
    ap.add_argument("--timeout", type=float, default=120.0)
    args = ap.parse_args()
    deadline = time.monotonic() + args.timeout

    valid = DomainParticipant(args.domain)
    string_p = DomainParticipant(args.domain)
    short_p = DomainParticipant(args.domain)
    trailing_p = DomainParticipant(args.domain)
    clock_p = DomainParticipant(args.domain)
    reader = DataReader(valid, Topic(valid, "rt/perception", Perception, qos=LOCKSTEP_QOS), qos=LOCKSTEP_QOS)
    writers = {}
    for kind in TYPES:
        AsString, Short, Trailing, base = wrong_types(kind)
        topic = f"rt/{kind}"
        if kind == "perception":
            valid_topic = reader.topic
        else:
            valid_topic = Topic(valid, topic, base, qos=LOCKSTEP_QOS)
        writers[kind] = {
            "valid": DataWriter(valid, valid_topic, qos=FLOOD_QOS),
            "string": DataWriter(string_p, Topic(string_p, topic, AsString, qos=LOCKSTEP_QOS), qos=LOCKSTEP_QOS),
            "short": DataWriter(short_p, Topic(short_p, topic, Short, qos=LOCKSTEP_QOS), qos=LOCKSTEP_QOS),
            "trailing": DataWriter(trailing_p, Topic(trailing_p, topic, Trailing, qos=LOCKSTEP_QOS), qos=LOCKSTEP_QOS),
            "types": (AsString, Short, Trailing),
        }
    ClockTwist = _clock_twist()
    clock_w = DataWriter(clock_p, Topic(clock_p, "rt/clock", ClockTwist, qos=CLOCK_QOS), qos=CLOCK_QOS)

    sent = {f"/{kind}": {"early": 0} for kind in writers}
    for kind, w in writers.items():
        for t in range(2, 202):
            w["valid"].write(forged(kind, t))
            sent[f"/{kind}"]["early"] += 1

    k = -1
    while k < args.after:
        for s in reader.take(N=64):
            if isinstance(s, Perception):
                k = max(k, s.tick)
        if time.monotonic() > deadline:
            print(f"chaos_peer: no perception of tick >= {args.after} within {args.timeout} s", file=sys.stderr)
            sys.exit(1)
        time.sleep(0.01)

    for kind, w in writers.items():
        AsString, Short, Trailing = w["types"]
        n = sent[f"/{kind}"]
        n.update({"malformed": 0, "future": 0, "current": 0, "flood": 0})
        w["string"].write(AsString(data="x" * 12))
        w["short"].write(Short(data=7))
        good = forged(kind, k + 1)
        w["trailing"].write(Trailing(**{f: getattr(good, f) for f in good.__annotations__}, extra=2**64 - 1))
        n["malformed"] += 3
        for t in [k + 1, k + 2, k + 1000, 2**63, 2**64 - 1]:
            w["valid"].write(forged(kind, t))
            n["future"] += 1
        for t in range(max(0, k - 5), k + 21):
            w["valid"].write(forged(kind, t))
            n["current"] += 1
        for t in range(k + 3, k + 1103):
            w["valid"].write(forged(kind, t))
            n["flood"] += 1
    # a forged latched catalog (a newer version, a skill AMAF does not have): the strategy
    # takes the catalog only from the participant of its pinned skill_status writer
    cat_qos = Qos(RELIABLE, Policy.Durability.TransientLocal, Policy.History.KeepLast(1))
    cat_w = DataWriter(valid, Topic(valid, "rt/skill_catalog", SkillCatalog, qos=cat_qos), qos=cat_qos)
    cat_w.write(SkillCatalog(stamp=stamp(k), version=4_000_000_000, skills=[
        SkillDefinition(id="forged_skill", kind=0, control="decrease", property="distance", targets=1,
                        default_targets=["puck0"], steps=[], score=1.0)]))
    sent["/skill_catalog"] = {"forged": 1}
    for _ in range(3):
        clock_w.write(ClockTwist(linear=Vector3(1.0, 2.0, 3.0), angular=Vector3(4.0, 5.0, 6.0)))
    sent["/clock"] = {"malformed": 3}
    # Keep the writers (their history) alive until the samples are delivered.
    time.sleep(2.0)
    print(json.dumps({"started_after_tick": k, "sent": sent}))


def _clock_twist():
    """A geometry_msgs/Twist layout under the rosgraph_msgs/Clock type (40 bytes too many)."""
    @dataclass
    class ClockTwist(IdlStruct, typename="rosgraph_msgs::msg::dds_::Clock_"):
        linear: Vector3
        angular: Vector3
    return ClockTwist


if __name__ == "__main__":
    main()
