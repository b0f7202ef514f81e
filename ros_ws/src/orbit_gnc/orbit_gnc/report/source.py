"""What ``orbit-gnc report`` was given: a bag, or an experiment's results.

A bag is a rosbag2 folder (``metadata.yaml`` or ``*.mcap`` files) or one ``.mcap`` file;
an experiment is a folder holding ``results.json`` (``orbit-gnc experiment leo|geo --out
DIR``) or that file itself. Anything else is refused with one line naming the value.
"""
from __future__ import annotations

import json
from pathlib import Path

from orbit_gnc.graph.preflight import InputError

ARG = 'BAG_OR_RESULTS'


def detect_source(source: str | Path) -> tuple[str, Path]:
    """``('bag', path)`` or ``('experiment', path of results.json)``.

    Raises
    ------
    InputError
        Missing path, or neither a bag nor an experiment's results.
    """
    text = str(source)
    if not text.strip():
        raise InputError(f'{ARG}={text!r} is invalid: empty path')
    p = Path(text).expanduser()
    if not p.exists():
        raise InputError(f'{ARG}={text} is invalid: no such file or folder')
    if p.is_file():
        if p.suffix == '.mcap':
            return 'bag', p
        if p.suffix == '.json':
            return 'experiment', p
        raise InputError(f'{ARG}={text} is invalid: a file that is neither a bag (.mcap) nor an '
                         "experiment's results.json")
    if (p / 'results.json').is_file():
        return 'experiment', p / 'results.json'
    if (p / 'metadata.yaml').is_file() or any(p.glob('*.mcap')):
        return 'bag', p
    raise InputError(f'{ARG}={text} is invalid: the folder holds neither a bag (metadata.yaml or '
                     '*.mcap) nor results.json (orbit-gnc experiment ... --out DIR)')


def load_results(path: Path) -> dict:
    """The content of an experiment's ``results.json``: a mapping with a ``runs`` mapping.

    Raises
    ------
    InputError
        Unreadable, not JSON, or not an experiment's results.
    """
    try:
        data = json.loads(path.read_text(encoding='utf-8'))
    except OSError as exc:
        raise InputError(f'{ARG}={path} is invalid: cannot read it ({exc.strerror or exc})') from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        where = f' (line {exc.lineno})' if isinstance(exc, json.JSONDecodeError) else ''
        raise InputError(f'{ARG}={path} is invalid: not JSON{where}') from None
    if not isinstance(data, dict) or not isinstance(data.get('runs'), dict) or not data['runs']:
        raise InputError(f"{ARG}={path} is invalid: not an experiment's results (no 'runs' mapping)")
    return data
