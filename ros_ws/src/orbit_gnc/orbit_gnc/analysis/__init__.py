"""Analysis of recorded runs: what ``orbit-gnc bag metrics|plot|export|compare|info`` compute.

Reads bags only through :mod:`orbit_gnc.bag.io` and computes with the core
(``orbit_gnc_core``): the plant's saturation rule and the mission's metric set
(``experiment leo``'s ``leo_metrics``; GEO's ``geo.metrics.trajectory_metrics``, what
``launch geo_approach`` reports) are called, never re-implemented, so a bag and an
in-process run give the same numbers (LEO bit for bit; GEO bit for bit but for the
metrics read off rho, recorded in LVLH axes: round-off of one rotation).

- ``series``: samples per spacecraft (``/orbit/...`` or ``/<ns>/orbit/...`` topics), by
  mission: ``LeoSeries`` or ``GeoSeries`` (with attitude, target orbit and torque).
- ``bag_metrics``: the mission's metric set per spacecraft; ``bag_compare``: two runs side by side.
- ``bag_plot``: figures in the shared style (``orbit_gnc_core.figstyle``); ``bag_export``: CSV;
  ``bag_info``: the ``bag info`` text.
"""
