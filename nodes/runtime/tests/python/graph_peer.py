#!/usr/bin/env python3
"""The DDS graph as an independent stack sees it: every reader and writer that Cyclone DDS
(Python `cyclonedds`, pinned 11.0.1) discovers within `--seconds`, from its builtin
discovery topics (BuiltinDataReader; the plain DataReader crashes on them), with topic,
type and the QoS announced. Prints one JSON list on stdout: objects with `kind` (reader,
writer), `topic`, `type`, `reliability` (reliable, best_effort), `durability` (volatile,
transient_local, ...) and `depth` (keep-last depth when announced, else null).
"""
import argparse
import json
import time

from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription
from cyclonedds.core import Policy
from cyclonedds.domain import DomainParticipant


def describe(kind, s):
    rel = s.qos[Policy.Reliability] if Policy.Reliability in s.qos else None
    dur = s.qos[Policy.Durability] if Policy.Durability in s.qos else None
    hist = s.qos[Policy.History] if Policy.History in s.qos else None
    return {
        "kind": kind,
        "topic": s.topic_name,
        "type": s.type_name,
        "reliability": None if rel is None else ("best_effort" if "BestEffort" in repr(rel) else "reliable"),
        "durability": None if dur is None else repr(dur),
        "depth": getattr(hist, "depth", None),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--seconds", type=float, default=2.0)
    args = ap.parse_args()
    dp = DomainParticipant(args.domain)
    subs = BuiltinDataReader(dp, BuiltinTopicDcpsSubscription)
    pubs = BuiltinDataReader(dp, BuiltinTopicDcpsPublication)
    time.sleep(args.seconds)
    out = [describe("reader", s) for s in subs.take(N=10000)]
    out += [describe("writer", s) for s in pubs.take(N=10000)]
    print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
