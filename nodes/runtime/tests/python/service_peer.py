#!/usr/bin/env python3
"""A ROS 2 service client on Cyclone DDS (Python `cyclonedds`, pinned 11.0.1), in either
request layout a ROS 2 RMW uses:

- `--layout cyclone`: rmw_cyclonedds_cpp's, a 16-byte `cdds_request_header_t`
  { uint64 guid; int64 seq; } before the request body, echoed before the reply body;
- `--layout plain`: no header (rmw_fastrtps_cpp, rmw_connextdds put the request identity
  in the RTPS inline QoS instead, which this peer does not send).

It calls the parameter services of node `--node` (list, get, describe, set) and, with
`--reset SERVICE`, that std_srvs/srv/Empty service, each with the same layout, and checks
that every reply arrives in the layout of its request (with `cyclone`, the header echoes the
request's guid and seq). With `--events`, it first subscribes /parameter_events and reports
the events of `--node` it reads.
Prints one JSON object on stdout; exits 1 with the reason on stderr on a failure or timeout.
"""
import argparse
import json
import random
import sys
import time
import types
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int64, sequence, uint8, uint64
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from ros_idl import Time

RELIABLE = Policy.Reliability.Reliable(duration(seconds=1))
SERVICE_QOS = Qos(RELIABLE, Policy.Durability.Volatile, Policy.History.KeepLast(10))
EVENTS_QOS = Qos(RELIABLE, Policy.Durability.TransientLocal, Policy.History.KeepLast(1000))

T = "rcl_interfaces::msg::dds_::"


@dataclass
class ParameterValue(IdlStruct, typename=T + "ParameterValue_"):
    type: uint8
    bool_value: bool
    integer_value: int64
    double_value: float64
    string_value: str
    byte_array_value: sequence[uint8]
    bool_array_value: sequence[bool]
    integer_array_value: sequence[int64]
    double_array_value: sequence[float64]
    string_array_value: sequence[str]


@dataclass
class Parameter(IdlStruct, typename=T + "Parameter_"):
    name: str
    value: ParameterValue


@dataclass
class ParameterEvent(IdlStruct, typename=T + "ParameterEvent_"):
    stamp: Time
    node: str
    new_parameters: sequence[Parameter]
    changed_parameters: sequence[Parameter]
    deleted_parameters: sequence[Parameter]


@dataclass
class FloatingPointRange(IdlStruct, typename=T + "FloatingPointRange_"):
    from_value: float64
    to_value: float64
    step: float64


@dataclass
class IntegerRange(IdlStruct, typename=T + "IntegerRange_"):
    from_value: int64
    to_value: int64
    step: uint64


@dataclass
class ParameterDescriptor(IdlStruct, typename=T + "ParameterDescriptor_"):
    name: str
    type: uint8
    description: str
    additional_constraints: str
    read_only: bool
    dynamic_typing: bool
    floating_point_range: sequence[FloatingPointRange, 1]
    integer_range: sequence[IntegerRange, 1]


@dataclass
class ListParametersResult(IdlStruct, typename=T + "ListParametersResult_"):
    names: sequence[str]
    prefixes: sequence[str]


@dataclass
class SetParametersResult(IdlStruct, typename=T + "SetParametersResult_"):
    successful: bool
    reason: str


def service_types(srv, request_fields, response_fields, cyclone):
    """The request and response dataclasses of `srv` (`pkg::srv::dds_::Name`), with
    rmw_cyclonedds_cpp's header fields first when `cyclone`."""
    header = {"guid": uint64, "seq": int64} if cyclone else {}

    def make(suffix, fields):
        ann = dict(header)
        ann.update(fields)
        cls = types.new_class(srv.split("::")[-1] + suffix, (IdlStruct,),
                              {"typename": f"{srv}{suffix}_"},
                              lambda ns: ns.update({"__annotations__": ann}))
        return dataclass(cls)

    return make("_Request", request_fields), make("_Response", response_fields)


class Caller:
    def __init__(self, dp, cyclone, timeout):
        self.dp, self.cyclone, self.timeout = dp, cyclone, timeout
        self.guid = random.getrandbits(64)
        self.seq = 0
        self.endpoints = {}

    def call(self, name, srv, request_fields, response_fields, values):
        if name not in self.endpoints:
            req_t, resp_t = service_types(srv, request_fields, response_fields, self.cyclone)
            w = DataWriter(self.dp, Topic(self.dp, f"rq{name}Request", req_t), qos=SERVICE_QOS)
            r = DataReader(self.dp, Topic(self.dp, f"rr{name}Reply", resp_t), qos=SERVICE_QOS)
            self.endpoints[name] = (req_t, w, r)
        req_t, w, r = self.endpoints[name]
        deadline = time.monotonic() + self.timeout
        # Requests are volatile: resend (a new seq each time) until the server answers.
        while time.monotonic() < deadline:
            self.seq += 1
            fields = dict(values)
            if self.cyclone:
                fields.update(guid=self.guid, seq=self.seq)
            w.write(req_t(**fields))
            end = min(deadline, time.monotonic() + 0.5)
            while time.monotonic() < end:
                for s in r.take(N=16):
                    if not hasattr(s, "__dataclass_fields__"):
                        continue
                    if self.cyclone:
                        if s.guid != self.guid:
                            continue  # another client's reply
                        if s.seq > self.seq or s.seq < 1:
                            fail(f"{name}: reply header seq {s.seq} for requests up to {self.seq}")
                    return s
                time.sleep(0.02)
        fail(f"no reply from {name} within {self.timeout} s ({'cyclone' if self.cyclone else 'plain'} layout)")


def fail(msg):
    print(f"service_peer: {msg}", file=sys.stderr)
    sys.exit(1)


def value_json(v):
    return {1: v.bool_value, 2: v.integer_value, 3: v.double_value, 4: v.string_value,
            6: list(v.bool_array_value), 7: list(v.integer_array_value),
            8: list(v.double_array_value), 9: list(v.string_array_value)}.get(v.type)


def parse_value(text):
    """`-p`-like value: JSON number / bool / string / list."""
    try:
        j = json.loads(text)
    except json.JSONDecodeError:
        j = text
    pv = dict(type=0, bool_value=False, integer_value=0, double_value=0.0, string_value="",
              byte_array_value=[], bool_array_value=[], integer_array_value=[],
              double_array_value=[], string_array_value=[])
    if isinstance(j, bool):
        pv.update(type=1, bool_value=j)
    elif isinstance(j, int):
        pv.update(type=2, integer_value=j)
    elif isinstance(j, float):
        pv.update(type=3, double_value=j)
    elif isinstance(j, str):
        pv.update(type=4, string_value=j)
    else:
        fail(f"unsupported value {text}")
    return ParameterValue(**pv)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--node", required=True, help="fully qualified node name, /robot1/eslas_demo_node")
    ap.add_argument("--layout", choices=["cyclone", "plain"], required=True)
    ap.add_argument("--get", action="append", default=[], help="parameter to get and describe")
    ap.add_argument("--set", action="append", default=[], help="NAME=VALUE to set")
    ap.add_argument("--reset", help="std_srvs/srv/Empty service to call, e.g. /reset")
    ap.add_argument("--events", action="store_true", help="read /parameter_events of --node")
    ap.add_argument("--timeout", type=float, default=20.0)
    args = ap.parse_args()
    dp = DomainParticipant(args.domain)
    events_r = None
    if args.events:
        events_r = DataReader(dp, Topic(dp, "rt/parameter_events", ParameterEvent), qos=EVENTS_QOS)
    c = Caller(dp, args.layout == "cyclone", args.timeout)
    node = args.node.rstrip("/")
    srv = "rcl_interfaces::srv::dds_::"
    out = {"layout": args.layout}

    lst = c.call(f"{node}/list_parameters", srv + "ListParameters",
                 {"prefixes": sequence[str], "depth": uint64}, {"result": ListParametersResult},
                 {"prefixes": [], "depth": 0})
    out["list"] = sorted(lst.result.names)

    if args.get:
        got = c.call(f"{node}/get_parameters", srv + "GetParameters",
                     {"names": sequence[str]}, {"values": sequence[ParameterValue]},
                     {"names": args.get})
        out["get"] = {n: value_json(v) for n, v in zip(args.get, got.values)}
        out["types"] = {n: v.type for n, v in zip(args.get, got.values)}
        desc = c.call(f"{node}/describe_parameters", srv + "DescribeParameters",
                      {"names": sequence[str]}, {"descriptors": sequence[ParameterDescriptor]},
                      {"names": args.get})
        out["describe"] = {
            d.name: {"description": d.description, "read_only": d.read_only, "type": d.type,
                     "additional_constraints": d.additional_constraints,
                     "floating_point_range": [[r.from_value, r.to_value, r.step] for r in d.floating_point_range],
                     "integer_range": [[r.from_value, r.to_value, r.step] for r in d.integer_range]}
            for d in desc.descriptors
        }

    if args.set:
        params = []
        for s in args.set:
            name, _, text = s.partition("=")
            params.append(Parameter(name=name, value=parse_value(text)))
        res = c.call(f"{node}/set_parameters", srv + "SetParameters",
                     {"parameters": sequence[Parameter]}, {"results": sequence[SetParametersResult]},
                     {"parameters": params})
        out["set"] = [{"name": p.name, "successful": r.successful, "reason": r.reason}
                      for p, r in zip(params, res.results)]
        if args.get:
            got = c.call(f"{node}/get_parameters", srv + "GetParameters",
                         {"names": sequence[str]}, {"values": sequence[ParameterValue]},
                         {"names": args.get})
            out["get_after_set"] = {n: value_json(v) for n, v in zip(args.get, got.values)}

    if args.reset:
        c.call(args.reset, "std_srvs::srv::dds_::Empty",
               {"structure_needs_at_least_one_member": uint8},
               {"structure_needs_at_least_one_member": uint8},
               {"structure_needs_at_least_one_member": 0})
        out["reset"] = True

    if events_r is not None:
        time.sleep(0.3)
        evs = [e for e in events_r.take(N=1000) if isinstance(e, ParameterEvent) and e.node == node]
        out["events"] = [{"new": {p.name: value_json(p.value) for p in e.new_parameters},
                          "changed": {p.name: value_json(p.value) for p in e.changed_parameters}}
                         for e in evs]
    print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
