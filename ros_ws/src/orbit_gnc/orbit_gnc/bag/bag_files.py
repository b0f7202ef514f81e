"""Resolve a bag argument (rosbag2 folder or single ``.mcap``) to its storage files."""
from __future__ import annotations

import re
from pathlib import Path

import yaml

from orbit_gnc.bag.errors import BagError

_SPLIT_RE = re.compile(r'_(\d+)\.mcap$')


def _split_index(path: Path) -> int:
    match = _SPLIT_RE.search(path.name)
    return int(match.group(1)) if match else 0


def mcap_files(bag: str | Path) -> list[Path]:
    """Return the ``.mcap`` files of ``bag`` in split order.

    A folder lists ``metadata.yaml``'s ``relative_file_paths`` when it is
    readable, else every ``*.mcap`` sorted by the ``_N`` split index (a
    killed recorder may not have written metadata.yaml yet).

    Raises
    ------
    BagError
        If the path does not exist or holds no ``.mcap`` file.
    """
    path = Path(bag)
    if not path.exists():
        raise BagError(f'{path}: no such file or folder')
    if path.is_file():
        return [path]
    listed: list[Path] = []
    meta = path / 'metadata.yaml'
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_text(encoding='utf-8'))['rosbag2_bagfile_information']
            listed = [path / Path(p).name for p in info.get('relative_file_paths', [])]
        except (OSError, yaml.YAMLError, KeyError, TypeError, AttributeError):
            listed = []
    found = sorted(path.glob('*.mcap'), key=_split_index)
    if listed and all(p.is_file() for p in listed):
        # Files a killed recorder created after its last metadata.yaml update.
        return listed + [p for p in found if p not in listed]
    if not found:
        raise BagError(f'{path}: folder holds no .mcap file')
    return found
