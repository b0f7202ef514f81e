"""Build the complete ``ros2msg`` schema text rosbag2 stores for a type.

The text is the root ``.msg`` file followed by every (transitive) dependency
exactly once, each introduced by rosbag2's delimiter: a line of 80 ``=`` and
``MSG: pkg/Type``. Readers (rosbags, mcap_ros2, Foxglove) rebuild the type
from this text alone, so no dependency may be missing. The order is
rosbag2's (``rosbag2_cpp::LocalMessageDefinitionSource::get_full_text``):
depth first, the dependencies of each definition in sorted name order (a
``std::set``), each type at its first appearance.

Why not rosbags' ``Typestore.generate_msgdef(typename, ros_version=2)``:
rosbag2 stores the installed ``.msg`` files verbatim (comments, blank lines,
default values and constant spellings as written), while rosbags regenerates
a normalised text from its parsed field list (no comments, constants first,
every type fully qualified, dependencies in first-use order). Both decode the
same, but the bytes differ from what ``ros2 bag record`` writes for the same
type (``test_bag_offline.test_rosbags_msgdef_differs_from_rosbag2``), and
rosbags only knows the types of its bundled store, not a package installed
next to ours. So this module reads the ``.msg`` files itself.
"""
from __future__ import annotations

import functools
import re

from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.bag.io.interface_files import find_interface_file, split_type_name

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
        Root definition, then for each dependency (depth first, sorted per
        definition, each once) ``\\n`` + 80 ``=`` + ``\\nMSG: pkg/Type\\n`` + its text.

    Raises
    ------
    BagError
        If a ``.msg`` file cannot be found.
    """
    pkg, _, name = split_type_name(type_name)
    root = f'{pkg}/{name}'
    seen: set[str] = set()

    def append(dep_of: str, text: str) -> list[str]:
        parts = [text]
        for dep in sorted(_dependencies(dep_of.split('/', 1)[0], text)):
            if dep in seen:
                continue
            seen.add(dep)
            parts.append(f'\n{DELIMITER}\nMSG: {dep}\n')
            parts.extend(append(dep, _msg_text(dep)))
        return parts

    return ''.join(append(root, _msg_text(root)))
