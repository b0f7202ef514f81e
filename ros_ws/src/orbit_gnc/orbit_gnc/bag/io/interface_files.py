"""Locate installed ROS interface files (``share/<pkg>/msg/<Type>.msg|.json``).

The message packages from PyPI install their ``share`` tree under the venv
prefix; a colcon/apt install lists its prefixes in ``AMENT_PREFIX_PATH``.
Both are searched so the recorder works in either layout.
"""
from __future__ import annotations

import functools
import os
import sys
from pathlib import Path


@functools.lru_cache(maxsize=1)
def share_roots() -> tuple[Path, ...]:
    """Return the candidate ``share`` directories, most specific first."""
    roots: list[Path] = []
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            roots.append(Path(prefix) / 'share')
    roots.append(Path(sys.prefix) / 'share')
    # Fall back to the prefix the message packages were imported from
    # (``.../lib/pythonX.Y/site-packages`` -> prefix is three levels up).
    try:
        import builtin_interfaces
        roots.append(Path(builtin_interfaces.__file__).resolve().parents[4] / 'share')
    except ImportError:  # pragma: no cover - message packages always present here
        pass
    seen: list[Path] = []
    for root in roots:
        if root.is_dir() and root not in seen:
            seen.append(root)
    return tuple(seen)


def split_type_name(type_name: str) -> tuple[str, str, str]:
    """Split ``pkg/msg/Type`` (or ``pkg/Type``) into (pkg, interface kind, Type).

    Raises
    ------
    ValueError
        If the name does not have two or three parts.
    """
    parts = type_name.split('/')
    if len(parts) == 3:
        return parts[0], parts[1], parts[2]
    if len(parts) == 2:
        return parts[0], 'msg', parts[1]
    raise ValueError(f'not a ROS interface type name: {type_name!r}')


def find_interface_file(type_name: str, suffix: str) -> Path | None:
    """Return the installed ``share/<pkg>/<kind>/<Type><suffix>`` or ``None``."""
    pkg, kind, name = split_type_name(type_name)
    for root in share_roots():
        path = root / pkg / kind / f'{name}{suffix}'
        if path.is_file():
            return path
    return None
