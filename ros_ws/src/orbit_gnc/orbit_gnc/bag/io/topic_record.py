"""What the bag stores about one topic (one MCAP channel, one metadata.yaml entry)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class TopicRecord:
    """A recorded topic.

    Attributes
    ----------
    name : str
        Topic name, e.g. ``/orbit/relative_state``.
    type_name : str
        ``pkg/msg/Type``.
    qos_profiles : list of dict
        Offered QoS of the publishers, rosbag2 v9 dicts (see ``qos_yaml``).
    type_hash : str
        ``RIHS01_...`` type description hash ('' if unknown).
    serialization_format : str
        Always ``cdr`` for ROS 2.
    """

    name: str
    type_name: str
    qos_profiles: list[dict[str, Any]] = field(default_factory=list)
    type_hash: str = ''
    serialization_format: str = 'cdr'
