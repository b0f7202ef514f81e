"""Resolve a bag argument (rosbag2 folder or single ``.mcap``) to its storage files."""
from __future__ import annotations

import re
from pathlib import Path

import yaml

from orbit_gnc.bag.io.errors import BagError

_SPLIT_RE = re.compile(r'_(\d+)\.mcap$')


def _split_index(path: Path) -> int:
    match = _SPLIT_RE.search(path.name)
    return int(match.group(1)) if match else 0


def _listed_files(path: Path, meta: Path) -> tuple[list[Path], str | None]:
    """``relative_file_paths`` of ``meta``, or ([], why it cannot be used)."""
    try:
        text = meta.read_bytes().decode('utf-8')
    except OSError as exc:
        return [], f'cannot read ({exc.strerror})'
    except UnicodeDecodeError:
        return [], 'not UTF-8 text (binary or damaged)'
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' at line {mark.line + 1}' if mark is not None else ''
        return [], f'not valid YAML{where}'
    info = doc.get('rosbag2_bagfile_information') if isinstance(doc, dict) else None
    if not isinstance(info, dict):
        return [], "no 'rosbag2_bagfile_information' mapping"
    paths = info.get('relative_file_paths', [])
    if not isinstance(paths, list) or not all(isinstance(p, str) and p for p in paths):
        return [], "'relative_file_paths' is not a list of file names"
    listed = [path / Path(p).name for p in paths]
    missing = [p.name for p in listed if not p.is_file()]
    if missing:
        return [], f'lists missing file(s) {", ".join(missing)}'
    return listed, None


def resolve_files(bag: str | Path) -> tuple[list[Path], list[str]]:
    """Return the ``.mcap`` files of ``bag`` in split order, and warnings.

    A folder lists ``metadata.yaml``'s ``relative_file_paths`` when it is
    readable, else every ``*.mcap`` sorted by the ``_N`` split index (a
    killed recorder may not have written metadata.yaml yet). A metadata.yaml
    that exists but cannot be used (binary, invalid YAML, wrong structure,
    lists missing files) gives one warning line: the bag is then read from
    its MCAP files alone (their summaries carry everything the tools need),
    and ``orbit-gnc bag recover`` rewrites metadata.yaml.

    Raises
    ------
    BagError
        If the path does not exist or holds no ``.mcap`` file.
    """
    path = Path(bag)
    if not path.exists():
        raise BagError(f'{path}: no such file or folder')
    if path.is_file():
        return [path], []
    listed: list[Path] = []
    warnings: list[str] = []
    meta = path / 'metadata.yaml'
    found = sorted(path.glob('*.mcap'), key=_split_index)
    if meta.exists():
        listed, why = _listed_files(path, meta)
        if why is not None:
            warnings.append(f'{meta}: {why}; reading the {len(found)} .mcap file(s) in the '
                            "folder instead - 'orbit-gnc bag recover' rewrites it")
    if listed:
        # Files a killed recorder created after its last metadata.yaml update.
        return listed + [p for p in found if p not in listed], warnings
    if not found:
        raise BagError(f'{path}: folder holds no .mcap file')
    return found, warnings


def mcap_files(bag: str | Path) -> list[Path]:
    """Return the ``.mcap`` files of ``bag`` in split order (see :func:`resolve_files`)."""
    return resolve_files(bag)[0]
