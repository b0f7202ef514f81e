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
from rclpy.parameter import Parameter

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


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: name, default (its type fixes the ROS type), description.

    ``lo``/``hi`` give an inclusive numeric range (also applied per element of
    a double array); ``choices`` a set of allowed strings; ``length`` a fixed
    array length; ``read_only`` forbids run-time changes.
    """

    name: str
    default: Any
    description: str
    lo: float | None = None
    hi: float | None = None
    choices: Sequence[str] | None = None
    length: int | None = None
    read_only: bool = False
    kind: Any = None  # float|int|bool|str|'double[]'|'string[]'; None: from default

    @property
    def type_key(self):
        if self.kind is not None:
            return self.kind
        if isinstance(self.default, bool):
            return bool
        if isinstance(self.default, (list, tuple)):
            return 'string[]' if self.default and isinstance(self.default[0], str) else 'double[]'
        return type(self.default)

    def allowed(self) -> str:
        """Human-readable description of the allowed values."""
        parts = []
        if self.choices is not None:
            parts.append(f'one of {list(self.choices)}')
        if self.lo is not None or self.hi is not None:
            lo = '-inf' if self.lo is None else f'{self.lo:g}'
            hi = 'inf' if self.hi is None else f'{self.hi:g}'
            parts.append(f'in [{lo}, {hi}]')
        if self.length is not None:
            parts.append(f'{self.length} values')
        t = self.type_key
        ros_names = {float: 'double', int: 'integer', bool: 'bool', str: 'string'}
        parts.append(f'type {ros_names.get(t, t)}')
        return ', '.join(parts)

    def descriptor(self) -> ParameterDescriptor:
        d = ParameterDescriptor(
            name=self.name, type=_TYPES[self.type_key],
            description=self.description, read_only=self.read_only)
        d.additional_constraints = self.allowed()
        # ROS ranges apply to scalar parameters only (rcl rejects them on arrays).
        if self.type_key is float and self.lo is not None and self.hi is not None:
            d.floating_point_range = [FloatingPointRange(
                from_value=float(self.lo), to_value=float(self.hi), step=0.0)]
        elif self.type_key is int and self.lo is not None and self.hi is not None:
            d.integer_range = [IntegerRange(
                from_value=int(self.lo), to_value=int(self.hi), step=1)]
        return d

    def check(self, value) -> str | None:
        """Return None if ``value`` is allowed, else the reason (no parameter name)."""
        t = self.type_key
        if t is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        ok_type = {
            float: lambda v: isinstance(v, float),
            int: lambda v: isinstance(v, int) and not isinstance(v, bool),
            bool: lambda v: isinstance(v, bool),
            str: lambda v: isinstance(v, str),
            'double[]': lambda v: isinstance(v, (list, tuple)) and all(
                isinstance(x, (float, int)) and not isinstance(x, bool) for x in v),
            'string[]': lambda v: isinstance(v, (list, tuple)) and all(isinstance(x, str) for x in v),
        }[t](value)
        if not ok_type:
            return f'allowed: {self.allowed()}'
        items = list(value) if isinstance(value, (list, tuple)) else [value]
        if self.length is not None and len(items) != self.length:
            return f'allowed: {self.allowed()}'
        if self.choices is not None and any(x not in self.choices for x in items):
            return f'allowed: {self.allowed()}'
        if t in (float, int, 'double[]'):
            for x in items:
                if x != x or (self.lo is not None and x < self.lo) or (
                        self.hi is not None and x > self.hi):
                    return f'allowed: {self.allowed()}'
        return None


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

    def declare(self, defaults: dict | None = None) -> dict:
        """Declare all specs (``defaults`` overrides spec defaults, e.g. from the
        scenario file), validating the start-up values; returns ``values``.

        Raises StartupParameterError with a one-line message on the first bad value.
        """
        defaults = defaults or {}
        node_name = self.node.get_name()
        overrides = self.node._parameter_overrides  # rclpy keeps -p/--params-file here
        for spec in self.specs:
            default = defaults.get(spec.name, spec.default)
            if spec.type_key is float and isinstance(default, int) and not isinstance(default, bool):
                default = float(default)
            if spec.type_key == 'double[]':
                default = [float(x) for x in default]
            given = overrides.get(spec.name)
            value = default if given is None else _plain(given.value)
            # `-p x:=10` arrives as an integer; accept it for a double parameter
            # instead of failing on the ROS type check.
            if given is not None and spec.type_key is float and isinstance(value, int) \
                    and not isinstance(value, bool):
                value = float(value)
                overrides[spec.name] = Parameter(spec.name, value=value)
            if given is not None and spec.type_key == 'double[]' and isinstance(value, (list, tuple)):
                value = [float(x) for x in value]
                overrides[spec.name] = Parameter(spec.name, value=value)
            reason = spec.check(value)
            if reason is not None:
                raise StartupParameterError(
                    f'{node_name}: parameter {spec.name}={_fmt(value)} is invalid: {reason}')
            self.values[spec.name] = self.node.declare_parameter(
                spec.name, default, spec.descriptor()).value
        self.node.add_on_set_parameters_callback(self._on_set)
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
