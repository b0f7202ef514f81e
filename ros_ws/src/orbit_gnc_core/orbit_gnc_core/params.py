"""Parameter specifications of the nodes, ROS-free: name, default, unit, range, allowed values.

A mission (:mod:`orbit_gnc_core.missions`) says which parameters each node role has;
the ROS layer (``orbit_gnc.ros.params``) turns a spec into a parameter descriptor
and checks values with :meth:`ParamSpec.check`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence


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
