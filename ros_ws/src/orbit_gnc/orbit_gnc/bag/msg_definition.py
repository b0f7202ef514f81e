"""Build the complete ``ros2msg`` schema text rosbag2 stores for a type.

The text is the root ``.msg`` file followed by every (transitive) dependency
exactly once, each introduced by rosbag2's delimiter: a line of 80 ``=`` and
``MSG: pkg/Type``. Readers (rosbags, mcap_ros2, Foxglove) rebuild the type
from this text alone, so no dependency may be missing.
"""
from __future__ import annotations

import functools
import re

from orbit_gnc.bag.errors import BagError
from orbit_gnc.bag.interface_files import find_interface_file, split_type_name

DELIMITER = '=' * 80

PRIMITIVES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16',
    'uint16', 'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring',
    'time', 'duration',
})

# ``type name`` or ``type NAME=constant``; type may carry ``[N]``, ``[<=N]``, ``<=N``.
_FIELD_RE = re.compile(r'^\s*([A-Za-z_][\w/]*)\s*(?:<=\d+)?\s*(?:\[[^\]]*\])?\s+\w')


def _dependencies(package: str, text: str) -> list[str]:
    """Return the ``pkg/Type`` names referenced by the fields of ``text``."""
    deps: list[str] = []
    for raw_line in text.splitlines():
        line = raw_line.split('#', 1)[0]
        match = _FIELD_RE.match(line)
        if not match:
            continue
        base = match.group(1)
        if base in PRIMITIVES:
            continue
        if '/' in base:
            pkg, _, name = split_type_name(base)
        elif base == 'Header':
            # ROS 1 legacy spelling still accepted by rosidl.
            pkg, name = 'std_msgs', 'Header'
        else:
            pkg, name = package, base
        dep = f'{pkg}/{name}'
        if dep not in deps:
            deps.append(dep)
    return deps


@functools.lru_cache(maxsize=None)
def _msg_text(short_name: str) -> str:
    path = find_interface_file(short_name, '.msg')
    if path is None:
        raise BagError(f'message definition for {short_name} not found in any share/ directory')
    return path.read_text(encoding='utf-8')


@functools.lru_cache(maxsize=None)
def full_definition(type_name: str) -> str:
    """Return rosbag2's concatenated definition text of ``type_name``.

    Parameters
    ----------
    type_name : str
        ``pkg/msg/Type`` (or ``pkg/Type``).

    Returns
    -------
    str
        Root definition, then for each dependency (depth-first, first use
        order, each once) ``\\n`` + 80 ``=`` + ``\\nMSG: pkg/Type\\n`` + its text.

    Raises
    ------
    BagError
        If a ``.msg`` file cannot be found.
    """
    pkg, _, name = split_type_name(type_name)
    root = f'{pkg}/{name}'
    root_text = _msg_text(root)
    order: list[str] = []
    stack = list(reversed(_dependencies(pkg, root_text)))
    while stack:
        dep = stack.pop()
        if dep in order or dep == root:
            continue
        order.append(dep)
        dep_pkg = dep.split('/', 1)[0]
        stack.extend(reversed(_dependencies(dep_pkg, _msg_text(dep))))
    parts = [root_text]
    for dep in order:
        parts.append(f'\n{DELIMITER}\nMSG: {dep}\n{_msg_text(dep)}')
    return ''.join(parts)
