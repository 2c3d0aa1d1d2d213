#!/usr/bin/env python3
"""A late-joining transient-local reader on Cyclone DDS (Python `cyclonedds`): subscribes
eslas_msgs/Perception on `--topic` (reliable, transient-local, keep-last `--depth`, as
`Qos::Lockstep`), waits `--seconds` and prints the ticks it holds as one JSON list."""
import argparse
import json
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from ros_idl import Perception

ap = argparse.ArgumentParser()
ap.add_argument("--domain", type=int, required=True)
ap.add_argument("--topic", required=True)
ap.add_argument("--depth", type=int, default=16)
ap.add_argument("--seconds", type=float, default=1.5)
a = ap.parse_args()
dp = DomainParticipant(a.domain)
q = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.TransientLocal,
        Policy.History.KeepLast(a.depth))
r = DataReader(dp, Topic(dp, a.topic, Perception), qos=q)
time.sleep(a.seconds)
print(json.dumps([s.tick for s in r.take(N=100000) if isinstance(s, Perception)]), flush=True)
