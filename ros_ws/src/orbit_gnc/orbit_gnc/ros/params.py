"""Declare node parameters from a table of specs, with full descriptors.

Every parameter gets a description, a range (or a list of allowed values) and
``read_only`` where a change at run time is unsafe (time step, scenario, mode).
An invalid value given at start is refused with ONE line naming the parameter,
the value and what is allowed; run-time changes are checked the same way by an
on-set callback, and accepted ones are visible to the node on its next step
(the node reads ``self.values``, which the callback updates).
"""
from __future__ import annotations

import array
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)

_TYPES = {
    float: ParameterType.PARAMETER_DOUBLE,
    int: ParameterType.PARAMETER_INTEGER,
    bool: ParameterType.PARAMETER_BOOL,
    str: ParameterType.PARAMETER_STRING,
    'double[]': ParameterType.PARAMETER_DOUBLE_ARRAY,
    'string[]': ParameterType.PARAMETER_STRING_ARRAY,
}


class StartupParameterError(SystemExit):
    """Raised for an invalid start-up value; its message is the one line to print."""


from orbit_gnc_core.params import ParamSpec  # noqa: E402  (re-exported: the nodes' specs)


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """The ROS parameter descriptor of ``spec`` (description, type, range, read-only)."""
    d = ParameterDescriptor(
        name=spec.name, type=_TYPES[spec.type_key],
        description=spec.description, read_only=spec.read_only)
    d.additional_constraints = spec.allowed()
    # ROS ranges apply to scalar parameters only (rcl rejects them on arrays).
    if spec.type_key is float and spec.lo is not None and spec.hi is not None:
        d.floating_point_range = [FloatingPointRange(
            from_value=float(spec.lo), to_value=float(spec.hi), step=0.0)]
    elif spec.type_key is int and spec.lo is not None and spec.hi is not None:
        d.integer_range = [IntegerRange(
            from_value=int(spec.lo), to_value=int(spec.hi), step=1)]
    return d


def given_value(node, name: str):
    """The value given to ``node`` for ``name`` (``-p name:=v``, ``--params-file``), or None.

    Read through the public API: declared once with dynamic typing (so a value of any
    type is taken, and checked by us with a one-line message rather than refused by
    rclpy with a traceback), then undeclared so that the caller declares it properly.
    """
    param = node.declare_parameter(name, None, ParameterDescriptor(dynamic_typing=True))
    value = param.value
    node.undeclare_parameter(name)
    return None if value is None else _plain(value)


def _coerce(spec: ParamSpec, value):
    """``-p x:=10`` arrives as an integer: accept it for a double (and in double arrays)."""
    if spec.type_key is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if spec.type_key == 'double[]' and isinstance(value, list) and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in value):
        return [float(x) for x in value]
    return value


def _plain(value):
    """Array parameters arrive as array.array or tuples; use lists."""
    if isinstance(value, (list, tuple, array.array)):
        return list(value)
    return value


def _fmt(value) -> str:
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(_fmt(v) for v in value) + ']'
    return repr(value) if isinstance(value, str) else f'{value}'


@dataclass
class ParameterTable:
    """Declares a node's parameters and keeps their current values in ``values``.

    ``on_change(name, value)`` is called after an accepted run-time change.
    """

    node: Any
    specs: Sequence[ParamSpec]
    on_change: Callable[[str, Any], None] | None = None
    values: dict = field(default_factory=dict)

    given: set = field(default_factory=set)   # names given at start (-p, --params-file)
    _callback: bool = False

    def declare(self, defaults: dict | None = None, specs=None) -> dict:
        """Declare all specs (``defaults`` overrides spec defaults, e.g. from the
        scenario file), validating the start-up values; returns ``values``.

        Raises StartupParameterError with a one-line message on the first bad value.
        """
        defaults = defaults or {}
        node_name = self.node.get_name()
        if specs is None:
            specs = self.specs
        for spec in specs:
            default = defaults.get(spec.name, spec.default)
            if spec.type_key is float and isinstance(default, int) and not isinstance(default, bool):
                default = float(default)
            if spec.type_key == 'double[]':
                default = [float(x) for x in default]
            given = given_value(self.node, spec.name)
            value = default if given is None else _coerce(spec, given)
            if given is not None:
                self.given.add(spec.name)
            reason = spec.check(value)
            if reason is not None:
                raise StartupParameterError(
                    f'{node_name}: parameter {spec.name}={_fmt(value)} is invalid: {reason}')
            self.values[spec.name] = _plain(self.node.declare_parameter(
                spec.name, value, descriptor(spec), ignore_override=True).value)
        if specs is not self.specs:  # more parameters, after the first (their defaults depend on them)
            self.specs = [*self.specs, *specs]
        if not self._callback:
            self.node.add_on_set_parameters_callback(self._on_set)
            self._callback = True
        return self.values

    def _on_set(self, params) -> SetParametersResult:
        by_name = {s.name: s for s in self.specs}
        for p in params:
            spec = by_name.get(p.name)
            if spec is None:
                continue  # use_sim_time and other rclpy-owned parameters
            value = _plain(p.value)
            if spec.type_key is float and isinstance(value, int) and not isinstance(value, bool):
                return SetParametersResult(
                    successful=False, reason=f'{p.name}={_fmt(value)} is invalid: write a double ({value}.0)')
            if spec.read_only:
                return SetParametersResult(successful=False, reason=f'{p.name} is read-only')
            reason = spec.check(value)
            if reason is not None:
                return SetParametersResult(successful=False, reason=f'{p.name}={_fmt(value)} is invalid: {reason}')
        for p in params:
            if p.name in by_name:
                self.values[p.name] = _plain(p.value)
                if self.on_change is not None:
                    self.on_change(p.name, self.values[p.name])
        return SetParametersResult(successful=True)
