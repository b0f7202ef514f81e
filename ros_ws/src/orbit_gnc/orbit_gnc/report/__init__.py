"""``orbit-gnc report``: one self-contained HTML page of a bag or of an experiment's results.

The page carries everything it needs inline (Plotly's JavaScript bundle, the data of every
plot, the figures of an experiment as data URIs), so it opens offline, from a mail or a CI
artefact, in any browser. Modules (one job each):

- ``source``: what the input is (a bag folder or ``.mcap`` file, or an experiment folder or
  its ``results.json``); bad input raises :class:`orbit_gnc.graph.preflight.InputError`.
- ``units``: a metric key's unit from its name (``settle_time_s`` -> s) and human values
  (``3,420 s``, ``5.30 d``, ``60.0 km``, ``ok 339, soft_constraints 2``).
- ``specs``: plot specifications (Plotly figure dicts: typed-array data, units on every axis,
  min/max decimation of long series, limit lines as toggleable traces).
- ``bag_report``: every topic of a bag (per spacecraft of a formation), the metrics of
  ``orbit_gnc.analysis.bag_metrics``, GEO attitude error and torque, the stored scenario.
- ``experiment_report``: every run of an experiment (one bar chart per metric), the metrics
  table, the claim verdicts where results.json has them, the parameters, the figures.
- ``page``: the HTML page (sections, tables, the inline bundle, the start-up script that
  draws the plots and sets ``window.__orbitReport`` for tests).

:func:`build_report` ties them together.
"""
from __future__ import annotations

from pathlib import Path


def build_report(source: str | Path, out: str | Path, *, scenario: str | None = None,
                 max_points: int = 4000, title: str | None = None) -> dict:
    """Write the HTML report of ``source`` (a bag or an experiment's results) to ``out``.

    Returns a summary: ``{'kind', 'path', 'bytes', 'plots', 'tables'}``.

    Raises
    ------
    orbit_gnc.graph.preflight.InputError
        ``source`` is neither a bag nor an experiment's results.
    orbit_gnc.bag.io.errors.BagError
        The bag cannot be read.
    """
    from orbit_gnc.report.page import render_page
    from orbit_gnc.report.source import detect_source

    kind, path = detect_source(source)
    if kind == 'bag':
        from orbit_gnc.report.bag_report import bag_report
        rep = bag_report(path, scenario=scenario, max_points=max_points)
    else:
        from orbit_gnc.report.experiment_report import experiment_report
        rep = experiment_report(path, max_points=max_points)
    if title:
        rep.title = title
    html = render_page(rep)
    out = Path(out)
    out.write_text(html, encoding='utf-8')
    return {'kind': kind, 'path': out, 'bytes': out.stat().st_size, 'plots': rep.plot_count(),
            'tables': rep.table_count()}
