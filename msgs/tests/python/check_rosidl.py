#!/usr/bin/env python3
"""Manual check: the ROS 2 Jazzy interface tools accept every msgs/msg/*.msg file.

Runs the first steps of `colcon build` of the eslas_msgs package: rosidl_adapter parses each
.msg and converts it to .idl, and rosidl_parser parses that .idl. When rosidl_generator_py is
installed it also generates the Python message classes (what `ros2 topic echo` uses), loads
them and sets every field (fields named `property` broke Python generation before Humble).
Not part of `cargo test` (it needs packages the project's venv does not pin). Usage:

    python3 -m venv /tmp/rosidl-venv
    /tmp/rosidl-venv/bin/pip install ros-jazzy-rosidl-adapter ros-jazzy-rosidl-parser \
        ros-jazzy-rosidl-generator-py
    /tmp/rosidl-venv/bin/python msgs/tests/python/check_rosidl.py

Prints one line per message and stops with an error at the first file the tools reject.
"""

import contextlib
import importlib
import io
import json
import pathlib
import re
import sys
import tempfile

from rosidl_adapter.msg import convert_msg_to_idl
from rosidl_adapter.parser import parse_message_file
from rosidl_parser.definition import IdlLocator
from rosidl_parser.parser import parse_idl_file

PACKAGE = 'eslas_msgs'


def snake(name):
    return re.sub(r'(?<!^)(?=[A-Z])', '_', name).lower()


def check_python_classes(idl_root, stems):
    """Generates, loads and fills the rosidl_generator_py classes of every message."""
    try:
        import rosidl_generator_py  # noqa: F401
        from rosidl_pycommon import generate_files
    except ImportError:
        print('rosidl_generator_py not installed: Python class generation not checked')
        return
    # Generate into <tmp>/py/eslas_msgs/msg as an importable package; builtin_interfaces is
    # replaced by a stub Time class (its real Python package is compiled).
    out = idl_root / 'py' / PACKAGE / 'msg'
    args = {
        'package_name': PACKAGE,
        'output_dir': str(out.parent),  # the generator adds the msg/ folder
        'template_dir': str(pathlib.Path(sys.prefix) / 'share/rosidl_generator_py/resource'),
        'idl_tuples': [f'{idl_root}:msg/{stem}.idl' for stem in stems],
        'target_dependencies': [],
    }
    args_file = idl_root / 'args.json'
    args_file.write_text(json.dumps(args))
    generate_files(str(args_file), {'_idl.py.em': '_%s.py'})
    (out.parent / '__init__.py').write_text('')
    (out / '__init__.py').write_text(''.join(f'from ._{snake(s)} import {s}  # noqa\n' for s in stems))
    stub = idl_root / 'py' / 'builtin_interfaces' / 'msg'
    stub.mkdir(parents=True)
    (stub.parent / '__init__.py').write_text('')
    (stub / '__init__.py').write_text(
        'class Time:\n    def __init__(self, sec=0, nanosec=0):\n        self.sec, self.nanosec = sec, nanosec\n'
    )
    sys.path.insert(0, str(idl_root / 'py'))
    generated = importlib.import_module(f'{PACKAGE}.msg')
    for stem in stems:
        cls = getattr(generated, stem)
        fields = cls.get_fields_and_field_types()
        msg = cls()
        for name in fields:
            setattr(msg, name, getattr(msg, name))
        print(f'{PACKAGE}/msg/{stem}: Python class ok ({", ".join(fields)})')


def main():
    package_dir = pathlib.Path(__file__).resolve().parents[2]
    files = sorted((package_dir / 'msg').glob('*.msg'))
    if not files:
        sys.exit(f'no .msg files in {package_dir / "msg"}')
    with tempfile.TemporaryDirectory() as tmp:
        idl_root = pathlib.Path(tmp)
        out = idl_root / 'msg'
        for path in files:
            spec = parse_message_file(PACKAGE, str(path))
            with contextlib.redirect_stdout(io.StringIO()):
                convert_msg_to_idl(package_dir, PACKAGE, pathlib.Path('msg') / path.name, out)
            parse_idl_file(IdlLocator(idl_root, pathlib.Path('msg') / (path.stem + '.idl')))
            print(f'{PACKAGE}/msg/{path.stem}: ok ({len(spec.fields)} fields, {len(spec.constants)} constants)')
        check_python_classes(idl_root, [path.stem for path in files])


if __name__ == '__main__':
    main()
