"""rosbag2-layout MCAP bags: file I/O (:mod:`orbit_gnc.bag.io`) and replay (``player``).

- :mod:`orbit_gnc.bag.io`: writing, reading, integrity, recovery and
  verification of bag files, without ROS (no rclpy).
- ``player``: ``orbit-gnc bag play`` (the only module here that uses rclpy).

What is computed from a bag's content (time series, metrics, figures, CSV,
``bag info`` text) lives in :mod:`orbit_gnc.analysis`, which uses this layer
and never the other way round.
"""
