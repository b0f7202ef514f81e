"""Decode recorded CDR bytes without rclpy, with rosbags' Jazzy typestore.

Types not in the Jazzy store (none of the contract topics) are registered
from the bag's own ``ros2msg`` schema text.
"""
from __future__ import annotations

import functools

from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from orbit_gnc.bag.io.errors import BagError


@functools.lru_cache(maxsize=1)
def typestore():
    """The shared Jazzy typestore."""
    return get_typestore(Stores.ROS2_JAZZY)


def ensure_type(type_name: str, schema_text: str = '') -> None:
    """Register ``type_name`` from ``schema_text`` if the store lacks it."""
    store = typestore()
    if type_name in store.fielddefs or not schema_text:
        return
    try:
        store.register(_types_from_schema(type_name, schema_text))
    except Exception as exc:  # noqa: BLE001 - any parse failure is one bad schema
        raise BagError(f'cannot register type {type_name} from the bag schema: {exc}') from None


def _types_from_schema(type_name: str, text: str) -> dict:
    """Parse rosbag2's concatenated definition into rosbags type dicts."""
    types: dict = {}
    parts = text.split('\n' + '=' * 80 + '\n')
    types.update(get_types_from_msg(parts[0], type_name))
    for part in parts[1:]:
        header, _, body = part.partition('\n')
        name = header.removeprefix('MSG: ').strip()
        if name.count('/') == 1:
            pkg, short = name.split('/')
            name = f'{pkg}/msg/{short}'
        types.update(get_types_from_msg(body, name))
    return types


def decode(data: bytes, type_name: str):
    """Deserialize CDR ``data`` of ``type_name`` to a rosbags message object."""
    try:
        return typestore().deserialize_cdr(data, type_name)
    except KeyError:
        raise BagError(f'type {type_name} unknown to the Jazzy typestore') from None
    except Exception as exc:  # noqa: BLE001 - truncated or foreign bytes
        raise BagError(f'cannot decode a {type_name} message: {exc}') from None
