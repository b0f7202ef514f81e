"""Look up the ROS 2 type description hash (``RIHS01_...``) of a type.

rosbag2 stores it per channel (``topic_type_hash``) and per topic in
metadata.yaml (``type_description_hash``); rosidl installs it in
``share/<pkg>/msg/<Type>.json``.

Why not rosbags' ``Typestore.hash_rihs01(typename)``: it recomputes the hash
from its own parsed field list and agrees with rosidl for most types, but not
for a ``char`` field. In ROS 2 ``.msg`` files ``char`` is an alias of
``uint8``, and rosidl hashes it as ``FIELD_TYPE_UINT8`` (3); rosbags hashes
it as ``FIELD_TYPE_CHAR`` (13). So ``std_msgs/msg/Char``,
``rmw_dds_common/msg/Gid`` and ``service_msgs/msg/ServiceEventInfo`` (in every
service event type) and each type that contains them get a hash no ROS
node announces (``test_bag_offline.test_rosbags_rihs01_differs_for_char``).
rosbags also knows only the types of its bundled store. This module returns
rosidl's own value, as rosbag2 stores what the publishers announce.
"""
from __future__ import annotations

import functools
import json

from orbit_gnc.bag.io.interface_files import find_interface_file, split_type_name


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
