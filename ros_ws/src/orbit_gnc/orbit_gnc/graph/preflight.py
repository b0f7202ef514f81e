"""Check every input of a graph run before any process starts: one line, exit code 2.

:func:`preflight` validates what ``orbit-gnc launch`` was given: the scenario
(through the core loader and its schema, with the ``--duration`` and
``--controller`` overrides), the ``--params-file`` (ROS 2 shape, node names,
parameter names the target node declares, value types and ranges), the
``--bag`` folder and the ``--run-dir``. Any problem raises :class:`InputError`
with ONE line naming the option, the value and what is allowed.

The path helpers (:func:`check_output_dir`, :func:`check_output_file`) are shared
by the in-process commands (``experiment``, ``tune``, ``campaign``). Nothing here
imports rclpy at module level.
"""
from __future__ import annotations

import difflib
import math
import os
import uuid
from pathlib import Path

import yaml

PLANT = 'orbit_sim_node'
POSITION = 'orbit_mpc_node'
ATTITUDE = 'attitude_pd_node'
NODES = (POSITION, ATTITUDE, PLANT)
WILDCARDS = ('/**', '**')
# Parameters rclpy declares on every node, and the metadata `orbit-gnc tune` writes under /**.
ROS_OWNED = ('use_sim_time', 'start_type_description_service')
META_PREFIXES = ('tuning_', 'qos_overrides.')


class InputError(ValueError):
    """A bad command-line input (one-line message)."""


def preflight(opts) -> dict:
    """Validate a run's inputs (``opts``: :class:`orbit_gnc.graph.bringup.RunOptions`).

    Returns the scenario as the run will see it. Raises :class:`InputError`. Creates
    nothing that it does not remove again.
    """
    sc = check_scenario(opts)
    if opts.params_file is not None:
        check_params_file(opts.params_file, sc)
    if opts.bag is not None:
        check_bag(opts.bag)
    if opts.run_dir is not None:
        check_output_dir('--run-dir', opts.run_dir, keep=False)
    return sc


# --- the scenario ------------------------------------------------------------------
def _number(name: str, value, *, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f'{name}={value!r} is invalid: must be a number')
    if not math.isfinite(value) or (positive and not value > 0):
        raise InputError(f'{name}={value} is invalid: allowed a finite number > 0')
    return float(value)


def check_scenario(opts) -> dict:
    """Load the scenario with the run's overrides through the core loader (schema-checked)."""
    from orbit_gnc_core.missions import mission_of
    from orbit_gnc_core.scenario import load_scenario

    if opts.duration_s is not None:
        _number('--duration', opts.duration_s)
    try:
        base = load_scenario(opts.scenario)
        mission = mission_of(base)
        overrides = mission.run_overrides(base, dict(opts.overrides or {}), opts.duration_s,
                                          opts.controller)
        sc = load_scenario(opts.scenario, overrides or None)
        dt, length = mission.timing(sc, {})
        if length < dt:
            raise InputError(f'--duration={length:g} is invalid: allowed >= one control step '
                             f'({dt:g} s)')
    except InputError:
        raise
    except (ValueError, FileNotFoundError) as exc:   # ScenarioError, ParameterError: one line
        raise InputError(str(exc)) from None
    return sc


# --- the parameter file -------------------------------------------------------------
def _node_specs(sc: dict) -> dict:
    """{node name: {parameter name: ParamSpec}} as each node would declare them for ``sc``."""
    from orbit_gnc_core.formation import members
    from orbit_gnc_core.missions import mission_of

    from orbit_gnc.ros.params import ParamSpec
    from orbit_gnc.ros.plant_params import plant_node_specs

    mission = mission_of(sc)
    msc = members(sc)[0][1]
    scenario = ParamSpec('scenario', sc['name'], 'scenario name or YAML path', read_only=True)
    diag_period = ParamSpec('diagnostics_period_s', 1.0, '', lo=0.01, hi=3600.0, read_only=True)

    def role_specs(role):
        case_specs = mission.case_params(role, msc)
        case = {c.name: c.default for c in case_specs}
        return case_specs + mission.params(role, msc, case)

    specs = {POSITION: [scenario, diag_period, *role_specs('position')],
             ATTITUDE: [scenario, diag_period, *role_specs('attitude')],
             PLANT: [scenario, *plant_node_specs(*mission.timing(msc, {}), mission.roles(msc))]
             + role_specs('plant')}
    return {node: {s.name: s for s in lst} for node, lst in specs.items()}


def _flatten(params: dict, prefix: str = '') -> dict:
    """Nested parameter namespaces (``a: {b: 1}``) as dotted names (``a.b``), as ROS reads them."""
    out = {}
    for k, v in params.items():
        name = f'{prefix}{k}'
        if isinstance(v, dict):
            out.update(_flatten(v, name + '.'))
        else:
            out[name] = v
    return out


def _ros_value_problem(value) -> str | None:
    """What rcl's YAML parameter parser would refuse, or None."""
    if value is None:
        return 'has no value'
    if isinstance(value, float) and value != value:
        return 'is NaN'
    if isinstance(value, list):
        kinds = {bool if isinstance(x, bool) else type(x) for x in value}
        if not value:
            return 'is an empty list (its type cannot be known)'
        if len(kinds) > 1:   # rcl: "Sequence should be of same type"
            return 'mixes value types in one list (write 1.0, not 1, in a list of doubles)'
        if kinds - {bool, int, float, str}:
            return 'holds a nested list or mapping'
        if any(isinstance(x, float) and x != x for x in value):
            return 'holds NaN'
    elif not isinstance(value, (bool, int, float, str)):
        return f'has an unsupported type {type(value).__name__}'
    return None


def check_params_file(path: str, sc: dict) -> None:
    """A ROS 2 parameter YAML for the graph's nodes: shape, node and parameter names, values."""
    opt = f'--params-file={path}'
    p = Path(path)
    if not p.is_file():
        raise InputError(f'{opt} is invalid: no such file' if not p.exists() else f'{opt} is invalid: not a file')
    try:
        from orbit_gnc_core.scenario import ScenarioLoader   # YAML 1.2 floats (1e8), as rcl reads them

        data = yaml.load(p.read_text(encoding='utf-8'), Loader=ScenarioLoader)  # noqa: S506 (a SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark is not None else ''
        raise InputError(f'{opt} is invalid: not YAML{where}: {getattr(exc, "problem", None) or exc}') from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f'{opt} is invalid: cannot read it ({exc})') from None
    shape = 'allowed the ROS 2 shape NODE: {ros__parameters: {NAME: VALUE}}'
    if not isinstance(data, dict) or not data:
        raise InputError(f'{opt} is invalid: top level must be a mapping of node names; {shape}')
    try:
        specs = _node_specs(sc)
    except ValueError as exc:
        raise InputError(f'{opt}: {exc}') from None
    for node_key, section in data.items():
        node = str(node_key).lstrip('/') if str(node_key) not in WILDCARDS else '/**'
        if node != '/**' and node not in NODES:
            close = difflib.get_close_matches(node, list(NODES), n=1, cutoff=0.6)
            hint = f"did you mean '{close[0]}'?" if close else f"allowed {', '.join(NODES)} or /**"
            raise InputError(f"{opt}: unknown node '{node_key}' ({hint})")
        if not isinstance(section, dict) or set(section) != {'ros__parameters'} \
                or not isinstance(section['ros__parameters'], (dict, type(None))):
            raise InputError(f"{opt}: node '{node_key}' is invalid: {shape}")
        targets = list(NODES) if node == '/**' else [node]
        for name, value in _flatten(section['ros__parameters'] or {}).items():
            _check_param(opt, node_key, node, targets, specs, sc, name, value)


def _check_param(opt, node_key, node, targets, specs, sc, name, value) -> None:
    where = f"{opt}: {node_key}.ros__parameters.{name}"
    if name in ROS_OWNED or name.startswith(META_PREFIXES):
        if name == 'use_sim_time' and not isinstance(value, bool):
            raise InputError(f'{where}={value!r} is invalid: allowed true or false')
        return
    problem = _ros_value_problem(value)
    if problem:
        raise InputError(f'{where}={value!r} is invalid: the value {problem}')
    declared = [t for t in targets if name in specs[t]]
    case_param = _case_param(sc, name)
    if not declared and not case_param:
        known = sorted(set().union(*(specs[t] for t in targets)))
        close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
        hint = f"did you mean '{close[0]}'?" if close else f"allowed {', '.join(known)}"
        owner = node if node != '/**' else 'any node of the graph'
        raise InputError(f"{where} is not a parameter of {owner} ({hint})")
    for t in declared:
        reason = specs[t][name].check(value)
        if reason is not None:
            raise InputError(f'{where}={value!r} is invalid: {reason}')


def _case_param(sc: dict, name: str) -> bool:
    """A case key of the mission (``-p coupling:=paper``): it chooses other defaults."""
    from orbit_gnc_core.missions import mission_of

    mission = mission_of(sc)
    return any(name == s.name for role in ('plant', 'position', 'attitude')
               for s in mission.case_params(role, sc))


# --- command-line numbers (shared by experiment, tune, campaign) -------------------------
def check_int(option: str, value, lo: int) -> int | None:
    """``value`` (None: not given) must be an integer >= ``lo``."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(f'{option}={value!r} is invalid: allowed an integer >= {lo}')
    if value < lo:
        raise InputError(f'{option}={value} is invalid: allowed >= {lo}')
    return value


def check_positive(option: str, value) -> float | None:
    """``value`` (None: not given) must be a finite number > 0."""
    if value is None:
        return None
    return _number(option, value)


# --- output paths ---------------------------------------------------------------------
def _created_chain(path: Path) -> list[Path]:
    """The folders of ``path`` (itself included) that do not exist yet, deepest last."""
    missing = []
    p = path
    while not p.exists() and p != p.parent:
        missing.append(p)
        p = p.parent
    return list(reversed(missing))


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def _probe_dir(folder: Path, keep: bool) -> str | None:
    """Create ``folder`` and a probe file in it; None if that worked, else why not.

    ``keep=False`` removes again the folders it created.
    """
    if folder.exists() and not folder.is_dir():
        return 'exists and is not a folder'
    created = _created_chain(folder.absolute())
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        _remove(created)
        return f'cannot create the folder ({_reason(exc)})'
    probe = folder / f'.orbit_gnc_probe_{os.getpid()}_{uuid.uuid4().hex[:8]}'
    try:
        with open(probe, 'w') as fh:
            fh.write('probe')
    except OSError as exc:
        _remove(created)
        return f'cannot write in the folder ({_reason(exc)})'
    finally:
        try:
            probe.unlink()
        except OSError:
            pass
    if not keep:
        _remove(created)
    return None


def check_output_dir(option: str, path, *, keep: bool = True, must_be_empty: bool = False) -> Path:
    """Make sure folder ``path`` can be created and written: create it and a probe file.

    ``keep=False`` removes again what it created. ``must_be_empty``: an existing folder
    must be empty (a bag). Raises :class:`InputError` naming ``option``.
    """
    text = str(path)
    if not text.strip():
        raise InputError(f'{option}={text!r} is invalid: empty path')
    folder = Path(text).expanduser()
    if must_be_empty and folder.is_dir() and any(folder.iterdir()):
        raise InputError(f'{option}={text} is invalid: the folder exists and is not empty')
    why = _probe_dir(folder, keep)
    if why:
        raise InputError(f'{option}={text} is invalid: {why}')
    return folder


def check_output_file(option: str, path) -> Path:
    """Make sure file ``path`` can be written: its folder is created and probed; not a folder itself."""
    text = str(path)
    if not text.strip():
        raise InputError(f'{option}={text!r} is invalid: empty path')
    f = Path(text).expanduser()
    if f.is_dir():
        raise InputError(f'{option}={text} is invalid: is a folder, allowed a file path')
    why = _probe_dir(f.parent, keep=True)
    if why:
        raise InputError(f'{option}={text} is invalid: its folder {f.parent} {why}'
                         if why.startswith('exists') else f'{option}={text} is invalid: {why}')
    if f.exists() and not os.access(f, os.W_OK):
        raise InputError(f'{option}={text} is invalid: the file is not writable')
    return f


def _remove(created: list[Path]) -> None:
    for p in reversed(created):
        try:
            p.rmdir()
        except OSError:
            break


def check_bag(path) -> None:
    """``--bag``: a folder that does not exist yet (or is empty) under a writable parent."""
    check_output_dir('--bag', path, keep=False, must_be_empty=True)
