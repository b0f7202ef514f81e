"""The GEO mission's batch port: many closed loops at once on the compiled kernel.

PSO (:mod:`orbit_gnc_core.pso.objective`) and campaigns (:mod:`orbit_gnc_core.pso.campaign`)
fly their particles and cases here. The kernel integrates the same plant with the same
laws as the per-step ports (:class:`~orbit_gnc_core.missions.geo.plant.GeoPlantPort`, the
PD laws, :func:`orbit_gnc_core.loop.control_step`), thousands of times faster per step
(measured in docs/architecture.md): a 500 x 50 swarm through the per-step ports would
take about a day. ``through_ports`` flies one case through the per-step ports, and
``test_geo_batch_port.py`` holds both equal on PSO particles and campaign cases.
"""
from __future__ import annotations


class GeoBatchPort:
    """Cases as rows of :mod:`orbit_gnc_core.geo.layout` (``N_STATE`` states, ``P_COLS`` params)."""

    def simulate(self, y0_rows, param_rows, **options):
        """``geo.simulation.simulate_arrays``: (final states, metric rows ``layout.M_*``, records)."""
        from ...geo.simulation import simulate_arrays
        return simulate_arrays(y0_rows, param_rows, **options)

    def through_ports(self, sc: dict, y0, params, *, duration_s: float, dt_s: float):
        """``geo.closed_loop.run_rows_through_ports``: one case, step by step through the ports."""
        from ...geo.closed_loop import run_rows_through_ports
        return run_rows_through_ports(sc, y0, params, duration_s=duration_s, dt_s=dt_s)
