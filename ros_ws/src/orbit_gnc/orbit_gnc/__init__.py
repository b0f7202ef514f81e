"""orbit_gnc: ROS 2 adapters (nodes) and the ``orbit-gnc`` command line around orbit_gnc_core."""
