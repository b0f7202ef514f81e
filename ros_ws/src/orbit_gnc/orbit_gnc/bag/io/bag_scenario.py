"""The scenario a bag was recorded with (``orbit_gnc_scenario`` MCAP metadata record).

The recorder stores the scenario YAML text verbatim; it is re-loaded with
the core's loader (``extends`` resolved against the shipped configs) so the
bag-side metrics use the same mass, thrust limit and orbit as the run.
"""
from __future__ import annotations

import tempfile
from pathlib import Path

from orbit_gnc.bag.io.bag_reader import Bag
from orbit_gnc.bag.io.errors import BagError

RECORD = 'orbit_gnc_scenario'


def scenario_of(bag: Bag, override: str | None = None) -> dict:
    """Return the scenario dict of ``bag`` (or of ``override``, a name or path).

    Raises
    ------
    BagError
        If the bag has no scenario record and no override is given.
    """
    from orbit_gnc_core.scenario import load_scenario
    try:
        if override:
            return load_scenario(override)
        rec = bag.metadata_record(RECORD)
        if not rec or not rec.get('yaml'):
            raise BagError(f'{bag.path}: no {RECORD} metadata record (record with '
                           "-p scenario_yaml:=NAME, or pass --scenario NAME)")
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"{rec.get('name') or 'scenario'}.yaml"
            path.write_text(rec['yaml'], encoding='utf-8')
            return load_scenario(path)
    except BagError:
        raise
    except (FileNotFoundError, ValueError, KeyError, TypeError) as exc:
        raise BagError(f'scenario of {bag.path}: {exc}') from None
