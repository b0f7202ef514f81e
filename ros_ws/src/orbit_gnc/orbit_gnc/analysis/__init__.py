"""Analysis of recorded runs: what ``orbit-gnc bag metrics|plot|export|compare|info`` compute.

Reads bags only through :mod:`orbit_gnc.bag.io` and computes with the core
(``orbit_gnc_core``): the plant's saturation rule and the metric set of
``experiment leo`` are called, never re-implemented, so a bag and an
in-process run give bit-identical numbers.

- ``series``: state/command samples per spacecraft (``/orbit/...`` or
  ``/<ns>/orbit/...`` topics).
- ``bag_metrics``: the LEO metric set per spacecraft; ``bag_compare``: two runs side by side.
- ``bag_plot``: figures; ``bag_export``: CSV; ``bag_info``: the ``bag info`` text.
"""
