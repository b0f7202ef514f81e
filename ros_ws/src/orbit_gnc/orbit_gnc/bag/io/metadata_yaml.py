"""rosbag2 ``metadata.yaml`` (version 9, as written by ROS 2 Jazzy).

The same dict, minus the top-level key, is what rosbag2 stores as
``serialized_metadata`` in each MCAP file's ``rosbag2`` metadata record.
Per-topic ``offered_qos_profiles`` must be the exact profiles written into
the MCAP channels: the rosbags directory reader pairs metadata topics with
channels by (topic, type, QoS) and silently yields nothing on a mismatch.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from orbit_gnc.bag.io.topic_record import TopicRecord
from orbit_gnc.bag.io.yaml_dump import dump_yaml

VERSION = 9
ROS_DISTRO = 'jazzy'


@dataclass
class FileStats:
    """Statistics of one storage file of a bag.

    Attributes
    ----------
    path : str
        File name relative to the bag folder.
    start_ns, end_ns : int
        Earliest and latest message log time [ns since epoch]; 0 if empty.
    message_count : int
        Number of messages.
    """

    path: str
    start_ns: int = 0
    end_ns: int = 0
    message_count: int = 0


def build_metadata(topics: list[tuple[TopicRecord, int]], files: list[FileStats],
                   custom_data: dict[str, str] | None = None) -> dict[str, Any]:
    """Return the ``rosbag2_bagfile_information`` dict.

    Parameters
    ----------
    topics : list of (TopicRecord, int)
        Each topic with its total message count.
    files : list of FileStats
        Storage files in order.
    custom_data : dict, optional
        Free-form string pairs (rosbag2 ``custom_data``).
    """
    counted = [f for f in files if f.message_count]
    start = min((f.start_ns for f in counted), default=0)
    end = max((f.end_ns for f in counted), default=0)
    return {
        'version': VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': max(0, end - start)},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': sum(f.message_count for f in files),
        'topics_with_message_count': [
            {
                'topic_metadata': {
                    'name': t.name,
                    'type': t.type_name,
                    'serialization_format': t.serialization_format,
                    'offered_qos_profiles': list(t.qos_profiles),
                    'type_description_hash': t.type_hash,
                },
                'message_count': int(count),
            }
            for t, count in topics
        ],
        # MCAP chunk compression is internal to the storage file, so rosbag2
        # (and this writer) leave bag-level compression empty; 'file' would
        # make readers expect a zstd-wrapped .mcap.zstd.
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [f.path for f in files],
        'files': [
            {
                'path': f.path,
                'starting_time': {'nanoseconds_since_epoch': f.start_ns},
                'duration': {'nanoseconds': max(0, f.end_ns - f.start_ns)},
                'message_count': f.message_count,
            }
            for f in files
        ],
        'custom_data': dict(custom_data) if custom_data else None,
        'ros_distro': ROS_DISTRO,
    }


def dump_serialized(info: dict[str, Any]) -> str:
    """YAML text of the inner dict (the MCAP ``rosbag2`` record's ``serialized_metadata``)."""
    return dump_yaml(info)


def write_metadata_yaml(folder: str | Path, info: dict[str, Any]) -> Path:
    """Write ``folder/metadata.yaml`` atomically (temp file + rename) and return its path."""
    path = Path(folder) / 'metadata.yaml'
    tmp = path.with_suffix('.yaml.tmp')
    text = dump_yaml({'rosbag2_bagfile_information': info})
    tmp.write_text(text, encoding='utf-8')
    os.replace(tmp, path)
    return path
