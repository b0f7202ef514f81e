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


def _legacy(path: Path, text: str) -> dict:
    """A bag recorded before scenarios named their mission (2026-12-15): the one mission
    whose schema takes the stored scenario (tried in turn; none or several: refused)."""
    from orbit_gnc_core.missions import available_missions
    from orbit_gnc_core.scenario import load_scenario

    fits = []
    for mission in available_missions():
        try:
            fits.append(load_scenario(path, {'mission': mission}))
        except ValueError:
            continue
    if len(fits) != 1:
        raise BagError(f'{path.name}: the stored scenario names no mission and fits '
                       f'{len(fits)} of {available_missions()}: pass --scenario NAME')
    return fits[0]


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
            try:
                return load_scenario(path)
            except ValueError as exc:
                if "missing key 'mission'" not in str(exc):
                    raise
                return _legacy(path, rec['yaml'])
    except BagError:
        raise
    except (FileNotFoundError, ValueError, KeyError, TypeError) as exc:
        raise BagError(f'scenario of {bag.path}: {exc}') from None
