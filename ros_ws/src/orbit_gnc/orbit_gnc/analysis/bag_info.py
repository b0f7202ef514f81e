"""``ros2 bag info``-style summary of a bag (files, duration, topics, sizes, QoS)."""
from __future__ import annotations

import datetime as dt

from orbit_gnc.bag.io.bag_reader import Bag
from orbit_gnc.bag.io.qos_yaml import parse_profiles


def _human_size(n_bytes: float) -> str:
    for unit in ('B', 'KiB', 'MiB', 'GiB'):
        if n_bytes < 1024 or unit == 'GiB':
            return f'{n_bytes:.1f} {unit}'
        n_bytes /= 1024
    return f'{n_bytes:.1f} GiB'  # pragma: no cover


def _stamp(ns: int) -> str:
    t = dt.datetime.fromtimestamp(ns / 1e9, tz=dt.timezone.utc)
    return f"{t.strftime('%b %d %Y %H:%M:%S')}.{ns % 1_000_000_000:09d} ({ns // 1_000_000_000}.{ns % 1_000_000_000:09d})"


def _qos_line(text: str) -> str:
    profiles = parse_profiles(text)
    if not profiles:
        return 'none offered'
    return '; '.join(f"{p.get('reliability')}/{p.get('durability')}/{p.get('history')}"
                     f"(depth {p.get('depth')})" for p in profiles)


def topic_sizes(bag: Bag) -> dict[str, int]:
    """Serialized payload bytes per topic [B] (reads every message)."""
    sizes: dict[str, int] = {}
    for m in bag.messages():
        sizes[m.topic] = sizes.get(m.topic, 0) + len(m.data)
    return sizes


def format_info(bag: Bag, with_sizes: bool = True) -> str:
    """Return the multi-line info text of ``bag``."""
    files = [f.path.name for f in bag.files]
    size = sum(f.path.stat().st_size for f in bag.files)
    duration_ns = max(0, bag.end_ns - bag.start_ns)
    library = bag.files[0].library if bag.files else ''
    lines = [
        f"{'Files:':<19}{files[0] if files else ''}",
        *[f"{'':<19}{name}" for name in files[1:]],
        f"{'Bag size:':<19}{_human_size(size)}",
        f"{'Storage id:':<19}mcap (profile ros2, writer '{library}')",
        f"{'ROS Distro:':<19}jazzy",
        f"{'Duration:':<19}{duration_ns / 1e9:.9f}s",
        f"{'Start:':<19}{_stamp(bag.start_ns) if bag.message_count else '-'}",
        f"{'End:':<19}{_stamp(bag.end_ns) if bag.message_count else '-'}",
        f"{'Messages:':<19}{bag.message_count}",
    ]
    if bag.partial:
        lines.append(f"{'Warning:':<19}no summary (recorder killed?); "
                     "read up to the last complete chunk - run 'orbit-gnc bag recover'")
    scen = bag.metadata_record('orbit_gnc_scenario')
    if scen:
        lines.append(f"{'Scenario:':<19}{scen.get('name', '')}")
    sizes = topic_sizes(bag) if with_sizes else {}
    topics = sorted(bag.topics.values(), key=lambda t: t.name)
    for i, t in enumerate(topics):
        head = 'Topic information: ' if i == 0 else ' ' * 19
        size_txt = f' | Size: {_human_size(sizes[t.name])}' if t.name in sizes else ''
        lines.append(f'{head}Topic: {t.name} | Type: {t.type_name} | Count: {t.count} | '
                     f'Serialization Format: {t.encoding}{size_txt}')
        lines.append(f"{'':<19}  QoS: {_qos_line(t.qos_text)} | Hash: {t.type_hash or '-'}")
    return '\n'.join(lines)
