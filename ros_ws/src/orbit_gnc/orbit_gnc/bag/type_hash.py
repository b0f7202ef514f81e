"""Look up the ROS 2 type description hash (``RIHS01_...``) of a type.

rosbag2 stores it per channel (``topic_type_hash``) and per topic in
metadata.yaml (``type_description_hash``); rosidl installs it in
``share/<pkg>/msg/<Type>.json``.
"""
from __future__ import annotations

import functools
import json

from orbit_gnc.bag.interface_files import find_interface_file, split_type_name


@functools.lru_cache(maxsize=None)
def type_hash(type_name: str) -> str:
    """Return the ``RIHS01_<hex>`` hash of ``type_name``, or ``''`` if unknown."""
    path = find_interface_file(type_name, '.json')
    if path is None:
        return ''
    pkg, kind, name = split_type_name(type_name)
    wanted = f'{pkg}/{kind}/{name}'
    try:
        for entry in json.loads(path.read_text(encoding='utf-8')).get('type_hashes', []):
            if entry.get('type_name') == wanted:
                return str(entry.get('hash_string', ''))
    except (OSError, ValueError):
        return ''
    return ''
