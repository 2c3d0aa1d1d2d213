#!/usr/bin/env python3
"""Independent CDR peer for msgs/tests/cdr_agreement.rs, built on the `rosbags` library.

Reads one JSON request on stdin:

    {"msg_dir": "<path to msgs/msg>",
     "cases": [{"label": str, "type": "pkg/msg/Name", "value": {...},
                "rust_cdr": "<hex, with the 4-byte header>", "schema": "<ros2msg text>" | null}]}

The eslas_msgs types are registered by parsing msg_dir/*.msg with get_types_from_msg (not the
Rust definitions); the standard types are the ones built into the ROS 2 Jazzy type store.
For every case it

* builds the message from "value" and serialises it (little endian) -> "rosbags_cdr" (hex),
* deserialises the Rust bytes -> "decoded" (plain JSON, the same shape as "value"),
* parses the Rust ros2msg schema text, if any, and compares every type it defines with the
  registered definition (field names and types, constants) -> "schema_errors".

Writes one JSON answer on stdout: {"rosbags_version": str, "cases": [{"label", "rosbags_cdr",
"decoded", "errors", "schema_errors"}]}. Per-case problems are reported in "errors", never
raised, so the Rust side can list every failure at once. Exits non-zero only when the
request itself cannot be handled.
"""

from __future__ import annotations

import importlib.metadata
import json
import pathlib
import sys
import traceback

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

NUMPY_DTYPES = {
    'bool': np.bool_,
    'byte': np.uint8,
    'char': np.uint8,
    'int8': np.int8,
    'uint8': np.uint8,
    'int16': np.int16,
    'uint16': np.uint16,
    'int32': np.int32,
    'uint32': np.uint32,
    'int64': np.int64,
    'uint64': np.uint64,
    'float32': np.float32,
    'float64': np.float64,
}


def build(store, typename, value):
    """A rosbags message object of `typename` from plain JSON `value`."""
    _, fields = store.fielddefs[typename]
    names = [name for name, _ in fields]
    extra = set(value) - set(names)
    missing = set(names) - set(value)
    if extra or missing:
        raise ValueError(
            f'{typename}: JSON fields differ from the .msg fields: '
            f'unexpected {sorted(extra)}, missing {sorted(missing)}'
        )
    kwargs = {name: build_field(store, desc, value[name]) for name, desc in fields}
    return store.types[typename](**kwargs)


def build_field(store, desc, value):
    kind, rest = desc
    if kind == Nodetype.BASE:
        return value
    if kind == Nodetype.NAME:
        return build(store, rest, value)
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        sub, count = rest
        if kind == Nodetype.ARRAY and len(value) != count:
            raise ValueError(f'fixed array of {count} given {len(value)} elements')
        if sub[0] == Nodetype.BASE and sub[1][0] in NUMPY_DTYPES:
            return np.array(value, dtype=NUMPY_DTYPES[sub[1][0]])
        return [build_field(store, sub, v) for v in value]
    raise ValueError(f'unknown field kind {kind}')


def plain(store, typename, msg):
    """Plain JSON of a rosbags message object."""
    _, fields = store.fielddefs[typename]
    return {name: plain_field(store, desc, getattr(msg, name)) for name, desc in fields}


def plain_field(store, desc, value):
    kind, rest = desc
    if kind == Nodetype.BASE:
        return value.item() if isinstance(value, np.generic) else value
    if kind == Nodetype.NAME:
        return plain(store, rest, value)
    sub = rest[0]
    if isinstance(value, np.ndarray):
        return value.tolist()
    return [plain_field(store, sub, v) for v in value]


def compare_schema(store, typename, schema):
    """Differences between the types a ros2msg schema defines and the registered ones."""
    errors = []
    try:
        parsed = get_types_from_msg(schema, typename)
    except Exception as exc:  # noqa: BLE001  (report, do not raise)
        return [f'rosbags cannot parse the schema: {exc!r}']
    if typename not in parsed:
        errors.append(f'schema does not define {typename}')
    for name, (consts, fields) in parsed.items():
        if name not in store.fielddefs:
            errors.append(f'schema defines {name}, unknown to the reference store')
            continue
        ref_consts, ref_fields = store.fielddefs[name]
        if list(fields) != list(ref_fields):
            errors.append(f'{name}: schema fields {fields} != reference {ref_fields}')
        if sorted(consts) != sorted(ref_consts):
            errors.append(f'{name}: schema constants {consts} != reference {ref_consts}')
    return errors


def run_case(store, case):
    out = {'label': case['label'], 'rosbags_cdr': None, 'decoded': None, 'errors': [], 'schema_errors': []}
    typename = case['type']
    if typename not in store.fielddefs:
        out['errors'].append(f'type {typename} unknown to rosbags (not built in, no .msg file)')
        return out
    try:
        msg = build(store, typename, case['value'])
        out['rosbags_cdr'] = bytes(store.serialize_cdr(msg, typename, little_endian=True)).hex()
    except Exception:  # noqa: BLE001
        out['errors'].append('rosbags serialisation failed: ' + traceback.format_exc(limit=3))
    try:
        decoded = store.deserialize_cdr(bytes.fromhex(case['rust_cdr']), typename)
        out['decoded'] = plain(store, typename, decoded)
    except Exception:  # noqa: BLE001
        out['errors'].append('rosbags could not decode the Rust bytes: ' + traceback.format_exc(limit=3))
    if case.get('schema') is not None:
        out['schema_errors'] = compare_schema(store, typename, case['schema'])
    return out


def main():
    request = json.load(sys.stdin)
    store = get_typestore(Stores.ROS2_JAZZY)
    msg_dir = pathlib.Path(request['msg_dir'])
    types = {}
    files = sorted(msg_dir.glob('*.msg'))
    if not files:
        raise SystemExit(f'no .msg files in {msg_dir}')
    for path in files:
        types.update(get_types_from_msg(path.read_text(encoding='utf-8'), f'eslas_msgs/msg/{path.stem}'))
    store.register(types)
    answer = {
        'rosbags_version': importlib.metadata.version('rosbags'),
        'cases': [run_case(store, case) for case in request['cases']],
    }
    json.dump(answer, sys.stdout)


if __name__ == '__main__':
    main()
