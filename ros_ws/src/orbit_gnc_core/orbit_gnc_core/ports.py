"""The mission contract: what the nodes, the in-process loop and the launcher rely on.

A mission (``orbit_gnc_core.missions.<name>``, picked by the scenario's ``mission:``
key) builds a :class:`Plant` and the :class:`Law` of each control role from a
scenario and the node parameters. Nothing outside the mission's folder knows which
mission it is: a plant says which signals it publishes (named and framed) and which
commands it takes; a law says which signals it reads and answers with one command.

Signals are values at the control instants t_k (published under ``orbit/<name>``):

====================  ===========================================================
kind ``pv``           (position [m], velocity [m/s]) in ``frame``
kind ``attitude``     (quaternion body from ``frame``, x y z w; body rate [rad/s])
kind ``accel``        acceleration [m/s^2] in ``frame``
====================  ===========================================================

Commands are a force [N] (role ``position``, topic ``orbit/thrust_cmd``) or a torque
[N m] (role ``attitude``, ``orbit/torque_cmd``), held over the control step (ZOH).

A mission may also offer a :class:`BatchPort` (``Mission.batch``): many closed loops of
its plant and laws at once, for gain searches and Monte Carlo campaigns, where thousands
of runs through the per-step ports would take minutes. Its cases are the same plant and
laws as packed rows, and ``through_ports`` flies one of them through the per-step ports:
tests hold the two equal (``test_geo_batch_port.py``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, Sequence

import numpy as np

from .params import ParamSpec


@dataclass(frozen=True)
class Signal:
    """One named, framed quantity a plant publishes every control step."""

    name: str            # topic orbit/<name>
    kind: str            # 'pv' | 'attitude' | 'accel'
    frame: str           # header.frame_id
    child_frame: str     # child_frame_id (pv, attitude)
    description: str
    law_input: bool      # a law may wait for it: published first, and on every resend


@dataclass(frozen=True)
class CommandPort:
    """One command a plant takes: the role that sends it, its topic, field and frame."""

    role: str            # 'position' | 'attitude'
    topic: str           # topic orbit/<topic>
    field: str           # 'force' | 'torque' of geometry_msgs/Wrench
    frame: str           # header.frame_id a command must carry
    answers: str         # the signal whose stamp the law answers (its primary input)
    source: str          # the node name whose commands the plant obeys by default


POSITION = CommandPort('position', 'thrust_cmd', 'force', '', 'relative_state', 'orbit_mpc_node')
ATTITUDE = CommandPort('attitude', 'torque_cmd', 'torque', 'body', 'attitude', 'attitude_pd_node')


@dataclass
class LawOutput:
    """One command: ``value`` in the role's frame ([N] force or [N m] torque), status, extras."""

    value: np.ndarray
    status: str = 'ok'
    info: dict = field(default_factory=dict)


class Plant(Protocol):
    """A mission's truth model, stepped with held commands (the plant never trusts them)."""

    signals: Sequence[Signal]
    commands: Sequence[CommandPort]
    t_s: float

    def read(self, name: str):
        """The signal ``name`` at ``t_s``: (r, v) for pv, (q_xyzw, omega) for attitude, a for accel."""

    def step(self, commands: dict, dt_s: float) -> dict:
        """Integrate ``dt_s`` [s] with ``{role: vector}`` held (missing roles: zero); return the
        commands as applied (after the plant's own limits), by role."""

    def failure(self) -> str | None:
        """None while the state is physical; else one line saying what failed (a non-finite
        state, a spacecraft below the Earth's surface). The run stops there: no step after
        it would mean anything (the node graph and the in-process loop both stop)."""

    def set_param(self, name: str, value) -> None:
        """A run-time change of one of the mission's plant parameters (limits)."""

    def log_blocks(self) -> list[tuple[str, int]]:
        """Named columns of one trajectory row after ``t_s`` (e.g. ``('x_hill', 6)``)."""

    def log_row(self, applied: dict | None) -> tuple:
        """Values of :meth:`log_blocks` now (``applied`` None: the initial row, commands NaN)."""

    def result_extras(self) -> dict:
        """Anything the mission's metrics need besides the trajectory (JSON-serialisable)."""


class Law(Protocol):
    """A control law: the signals it reads each step, one command out."""

    inputs: Sequence[str]    # signal names, or a command topic (e.g. thrust_cmd: that command)

    def command(self, t_s: float, values: dict) -> LawOutput:
        """The command for t_k = ``t_s`` from ``{input: value}`` (values as :meth:`Plant.read`)."""

    def idle(self) -> None:
        """Work for the next step, done after the command is out (off the critical path)."""

    def update(self, params: dict) -> None:
        """New parameter values (run-time change): takes effect from the next command."""


class BatchPort(Protocol):
    """Many closed loops of one mission at once (PSO swarms, Monte Carlo campaigns).

    A case is a state row and a parameter row (the plant's initial state; the laws' gains
    and limits, the plant's mass, coupling, ...), in the mission's own named layout.
    """

    def simulate(self, y0_rows: np.ndarray, param_rows: np.ndarray, **options):
        """Fly every case; returns the mission's batch result (metric rows by name)."""

    def through_ports(self, sc: dict, y0: np.ndarray, params: np.ndarray, *,
                      duration_s: float, dt_s: float):
        """Fly one case through the per-step Plant and Law ports (the reference)."""


class Mission(Protocol):
    """Builds a scenario's plant and laws, and says which parameters each node role has."""

    name: str
    signals: Sequence[Signal]        # what its plant publishes
    commands: Sequence[CommandPort]  # what its plant takes
    batch: BatchPort | None          # many runs at once (None: loop the per-step ports)

    def roles(self, sc: dict) -> tuple[str, ...]:
        """The control roles this scenario flies, e.g. ('position',) or ('position', 'attitude')."""

    def case_params(self, role: str, sc: dict) -> list[ParamSpec]:
        """Parameters declared first: they choose the defaults of the others (may be empty)."""

    def params(self, role: str, sc: dict, case: dict) -> list[ParamSpec]:
        """The node parameters of ``role`` ('plant', 'position', 'attitude') given the case values."""

    def timing(self, sc: dict, case: dict) -> tuple[float, float]:
        """(control step [s], run length [s]) of the scenario."""

    def run_overrides(self, sc: dict, overrides: dict, duration_s: float | None = None,
                      controller: str | None = None) -> dict:
        """``overrides`` plus what sets a run's length [s] and position law (``orbit-gnc launch``)."""

    def build_plant(self, sc: dict, values: dict) -> Plant:
        """The plant of ``sc`` with the plant node's parameter ``values``."""

    def build_law(self, role: str, sc: dict, values: dict) -> Law:
        """The law of ``role`` with that node's parameter ``values`` (raises ValueError: one line)."""

    def metrics(self, sc: dict, result: dict) -> dict:
        """The mission's metrics of a run's trajectory (the plant node's result)."""

